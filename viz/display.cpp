// viz/display.cpp — the X display and GL set-up that viz/scene.cpp and
// viz/chart.cpp share (see viz/display.hpp).
#include "viz/display.hpp"

#include <X11/Xlib.h>

#include <vtkAutoInit.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkRenderWindow.h>
#include <vtkWindowToImageFilter.h>

#include <cstdio>
#include <cstdlib>
#include <dlfcn.h>
#include <unistd.h>

// Every VTK module whose object factories the adapters rely on is
// initialised here, in the file every rendering path links.

VTK_MODULE_INIT(vtkRenderingOpenGL2);
VTK_MODULE_INIT(vtkInteractionStyle);
VTK_MODULE_INIT(vtkRenderingFreeType);
VTK_MODULE_INIT(vtkRenderingContextOpenGL2);
VTK_MODULE_INIT(vtkDomainsChemistryOpenGL2);
VTK_MODULE_INIT(vtkRenderingGL2PSOpenGL2);
VTK_MODULE_INIT(vtkIOExportGL2PS);

namespace mm_viz {

// VTK 9.1 aborts the process when it cannot open the X display, so the
// scene opens it and hands it to VTK.  Xvfb under load occasionally drops a
// new connection (seen here: a few percent of rapid connects get EOF before
// the setup reply), so the open is retried briefly before giving up.
// Mesa's software GL driver is loaded and unloaded with every X connection
// that creates a context, and each load leaves a few small blocks behind in
// code that is gone by exit, which LeakSanitizer (make test SAN=1) reports
// but can neither name nor suppress.  Keeping the driver loaded, as any
// long-running viewer does, leaves nothing to report; elsewhere (another
// driver, another path) nothing is pinned and nothing else changes.
static void pin_gl_driver()
{
    static const char *const paths[] = {
        "/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so",
        "/usr/lib/aarch64-linux-gnu/dri/swrast_dri.so",
        "/usr/lib/dri/swrast_dri.so",
    };
    for (const char *p : paths)
        if (dlopen(p, RTLD_NOW | RTLD_NODELETE))
            return;
}

// Xlib's default handlers print and exit(1), our usage-error status, from
// wherever the X call happened (a lost server in the middle of a render, a
// protocol error).  Xlib allows no return from a lost connection, so these
// handlers say what happened and end the process with status 2, the status
// of an unusable environment; the private Xvfb dies with us (it gets
// SIGTERM when its parent goes, see viz/xvfb.c).
static int on_x_io_error(Display *d)
{
    const char *name = d ? DisplayString(d) : nullptr;
    fprintf(stderr, "molmorph: lost the connection to X display '%s'; "
            "nothing was written\n", name ? name : "?");
    _exit(2);
}

static int on_x_error(Display *d, XErrorEvent *e)
{
    char text[256];
    XGetErrorText(d, e->error_code, text, sizeof text);
    fprintf(stderr, "molmorph: X error on display '%s': %s (request %d.%d)\n",
            DisplayString(d), text, (int)e->request_code, (int)e->minor_code);
    _exit(2);
}

// VTK needs OpenGL through GLX; without it vtkXOpenGLRenderWindow calls
// abort() when it finds no visual.  A server without the GLX extension (Xvfb
// -extension GLX, some remote displays) is refused here instead.
static bool has_glx(Display *d)
{
    int opcode = 0, event = 0, error = 0;
    return XQueryExtension(d, "GLX", &opcode, &event, &error) == True;
}

Display *open_display(const char *what, mm_err *err)
{
    pin_gl_driver();
    const char *name = getenv("DISPLAY");
    if (!name || !*name) {
        mm_err_set(err, MM_EUNSUP, "%s: no X display (DISPLAY is unset); VTK "
                   "renders through X11: start Xvfb (viz/xvfb.h) or run under "
                   "xvfb-run", what);
        return nullptr;
    }
    XSetIOErrorHandler(on_x_io_error);
    XSetErrorHandler(on_x_error);
    for (int attempt = 0; attempt < 25; attempt++) {
        Display *d = XOpenDisplay(nullptr);
        if (d && !has_glx(d)) {
            XCloseDisplay(d);
            mm_err_set(err, MM_EUNSUP, "%s: X display '%s' has no GLX "
                       "extension, which OpenGL rendering needs: use a server "
                       "with GLX, or unset DISPLAY to render on a private "
                       "Xvfb", what, name);
            return nullptr;
        }
        if (d)
            return d;
        usleep(20000);
    }
    mm_err_set(err, MM_EUNSUP, "%s: cannot open X display '%s'", what, name);
    return nullptr;
}

// Copies a render window's back buffer (RGB, bottom row first) into a
// caller's RGBA buffer, top row first, alpha 255.
int grab_rgba(vtkRenderWindow *win, int w, int h, unsigned char *rgba,
              const char *what, mm_err *err)
{
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(win);
    grab->SetInputBufferTypeToRGB();
    grab->ReadFrontBufferOff();
    grab->ShouldRerenderOff();
    grab->Update();
    vtkImageData *im = grab->GetOutput();
    int *dims = im->GetDimensions();
    if (dims[0] != w || dims[1] != h || im->GetNumberOfScalarComponents() != 3)
        return mm_err_set(err, MM_EINTERNAL,
                          "%s: grabbed %dx%d image with %d channels, wanted "
                          "%dx%d RGB", what, dims[0], dims[1],
                          im->GetNumberOfScalarComponents(), w, h);
    const unsigned char *src =
        static_cast<const unsigned char *>(im->GetScalarPointer());
    for (int y = 0; y < h; y++) {
        const unsigned char *row = src + (size_t)(h - 1 - y) * (size_t)w * 3;
        unsigned char *out = rgba + (size_t)y * (size_t)w * 4;
        for (int x = 0; x < w; x++) {
            out[4 * x + 0] = row[3 * x + 0];
            out[4 * x + 1] = row[3 * x + 1];
            out[4 * x + 2] = row[3 * x + 2];
            out[4 * x + 3] = 255;
        }
    }
    return MM_OK;
}

} // namespace mm_viz
