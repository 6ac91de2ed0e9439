// viz/display.hpp — internal to viz/: the X display and the image grab that
// the scene (viz/scene.cpp) and the charts (viz/chart.cpp) share.  C++ only;
// nothing here crosses a C header.
#ifndef MM_VIZ_DISPLAY_HPP
#define MM_VIZ_DISPLAY_HPP

#include <X11/Xlib.h>

#include "core/err.h"

class vtkRenderWindow;

namespace mm_viz {

// Opens the X display named by DISPLAY for VTK to render on (the caller
// owns it and closes it with XCloseDisplay after the VTK objects that use
// it).  NULL with err set (MM_EUNSUP) when DISPLAY is unset or the server
// cannot be reached; `what` prefixes the message.
Display *open_display(const char *what, mm_err *err);

// Copies a render window's back buffer (RGB, bottom row first) into the
// caller's RGBA buffer (w*h*4 bytes), top row first, alpha 255.
int grab_rgba(vtkRenderWindow *win, int w, int h, unsigned char *rgba,
              const char *what, mm_err *err);

} // namespace mm_viz

#endif
