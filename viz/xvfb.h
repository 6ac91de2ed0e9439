/* viz/xvfb.h — a private X server (Xvfb) for headless rendering.
 *
 * Debian's VTK 9.1 renders only through X11, so a run without a display
 * (a CI job, an ssh session) needs a virtual one.  mm_xvfb_start starts
 * `Xvfb -displayfd FD -screen 0 WxHx24 -nolisten tcp`: the server picks a
 * free display number itself, from :0 up, by binding the display's
 * sockets, which fails atomically when another server holds them (Linux's
 * abstract socket namespace), so concurrent starts never share a server; it
 * writes the number to the pipe FD once it accepts connections.  Such a
 * server makes no /tmp/.X<N>-lock file.  start sets DISPLAY for this
 * process and remembers what to undo; mm_xvfb_stop kills the server, reaps
 * it and restores DISPLAY.
 *
 * The caller owns the mm_xvfb (usually on the stack); no global state.  When
 * DISPLAY is already set and `force` is 0, start does nothing and stop is a
 * no-op, so callers can always pair the two calls.
 */
#ifndef MM_VIZ_XVFB_H
#define MM_VIZ_XVFB_H

#include <sys/types.h>

#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_xvfb {
    pid_t pid;              /* the server's process id, 0 when none started */
    int display;            /* its display number, -1 when none started */
    int had_display;        /* DISPLAY was set before start */
    char old_display[256];  /* its previous value, restored by stop */
} mm_xvfb;

typedef struct mm_xvfb_opts {
    int width, height;      /* screen size; must hold the largest window */
    int force;              /* start a server even when DISPLAY is set */
    double timeout_s;       /* how long to wait for the server to be ready */
} mm_xvfb_opts;

/* 1280x1024, force 0, timeout 10 s. */
void mm_xvfb_opts_default(mm_xvfb_opts *o);

/* Starts a server if needed (see above).  Fails with MM_EUNSUP and the message
 * "Xvfb not found: install it with `apt-get install xvfb`" when no Xvfb is on
 * PATH, with MM_EIO when it dies or does not become ready in time.  On failure
 * x holds no server and DISPLAY is unchanged.  opts may be NULL. */
int mm_xvfb_start(mm_xvfb *x, const mm_xvfb_opts *opts, mm_err *err);

/* Stops the server started by mm_xvfb_start (SIGTERM, then SIGKILL after 5 s),
 * reaps it and restores DISPLAY.  Safe on a handle that started nothing and
 * on a second call. */
int mm_xvfb_stop(mm_xvfb *x, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
