// viz/scene_impl.hpp — internal to viz/: what the interactive session
// (viz/session.cpp) needs from a scene (viz/scene.cpp) without seeing its
// layers.  C++ only.  Every pointer returned is borrowed from the scene.
#ifndef MM_VIZ_SCENE_IMPL_HPP
#define MM_VIZ_SCENE_IMPL_HPP

#include <cstddef>

#include "viz/scene.h"

class vtkRenderWindow;
class vtkSliderWidget;

namespace mm_viz {

const mm_scene_opts &scene_opts(const mm_scene *s);
vtkRenderWindow *scene_window(mm_scene *s);

// Opens the display on the first call and frames the content if nothing has
// framed it yet; then chooses depth peeling for what is visible.
int scene_prepare(mm_scene *s, mm_err *err);

// Re-renders after a change, with depth peeling only if something
// translucent shows.
void scene_rerender(mm_scene *s);

// Frames everything along the best view even while the camera is frozen
// (the `r` key), leaving the frozen state as it was.
void scene_reset_view(mm_scene *s);

// The nearest sphere of a visible, pickable layer under display pixel (x, y)
// (origin at the bottom left); false when there is none.
bool scene_pick_at(mm_scene *s, double x, double y, int *layer, size_t *index);

// The sliders of a running interaction (null outside one), for
// mm_scene_set_sliders.
void scene_set_sliders_widgets(mm_scene *s, vtkSliderWidget *time,
                               vtkSliderWidget *lod);
void scene_sliders_widgets(const mm_scene *s, vtkSliderWidget **time,
                           vtkSliderWidget **lod);

} // namespace mm_viz

#endif
