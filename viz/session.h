/* viz/session.h — the interactive window on a scene (viz/scene.h): VTK's
 * X interactor with a trackball camera, sphere picking, time and LOD
 * sliders, a repeating timer and scripted events.
 *
 * The scene stays the caller's; the callbacks borrow it while the window is
 * open.  Strings in mm_interact are borrowed for the duration of the call.
 */
#ifndef MM_VIZ_SESSION_H
#define MM_VIZ_SESSION_H

#include <stddef.h>

#include "core/err.h"
#include "viz/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Interactive window.  Every callback may be NULL; those returning int close
 * the window when they return non-zero.  Callbacks may change the scene
 * (update spheres, show layers, ...); the window re-renders after each. */
typedef struct mm_interact {
    void *user;
    /* A click (press and release without dragging) on a sphere of a pickable
     * layer: the nearest sphere under the cursor. */
    int (*on_pick)(void *user, mm_scene *s, int layer, size_t index);
    /* Any key other than the built-in ones, by its X keysym name ("Right",
     * "space", "n", ...). */
    int (*on_key)(void *user, mm_scene *s, const char *key);
    /* The time slider (shown when on_time is set) moved to t. */
    int (*on_time)(void *user, mm_scene *s, double t);
    /* The level-of-detail slider (shown when on_lod is set) moved to v. */
    int (*on_lod)(void *user, mm_scene *s, double v);
    /* Repeating timer every tick_ms milliseconds (when tick_ms > 0). */
    int (*on_tick)(void *user, mm_scene *s);
    /* Receives the shortcut help when `h` is pressed. */
    void (*on_help)(void *user, const char *text);
    double time_min, time_max, time_value;
    double lod_min, lod_max, lod_value;
    int tick_ms;
    const char *title;        /* window title (NULL: "molmorph") */
    const char *help;         /* extra help lines (keys on_key handles) */
    /* Events sent to the window once it is shown, one per 30 ms, for tests
     * and scripted demos: space-separated tokens, each a keysym ("Right",
     * "h", "q"), "pick:X,Y" (a click at pixel X,Y from the top left),
     * "time:V" or "lod:V" (move a slider to V).  The session ends after
     * the last event, as if `q` followed it (an empty script ends it at
     * once).  NULL: no script; the window stays until closed. */
    const char *script;
} mm_interact;

/* Zeroes cb and sets slider ranges to [0,1], values 0. */
void mm_interact_default(mm_interact *cb);

/* Opens the scene's window (the scene must have been created with
 * offscreen = 0) and runs the event loop until `q`, Escape, closing the
 * window, the end of the script, or a callback asking to close.  Built-in
 * keys: h help, r reset view, q/Escape quit; mouse: left drag rotates, right drag or wheel zooms, middle
 * drag pans, a left click picks. */
int mm_scene_interact(mm_scene *s, const mm_interact *cb, mm_err *err);

/* From a callback of a running mm_scene_interact: moves the time and LOD
 * sliders to these values (NAN leaves one where it is) without calling
 * on_time / on_lod, e.g. after a key stepped the frame.  A no-op outside an
 * interaction or for a slider that is not shown. */
void mm_scene_set_sliders(mm_scene *s, double time, double lod);

#ifdef __cplusplus
}
#endif

#endif
