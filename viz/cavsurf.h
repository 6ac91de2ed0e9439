/* viz/cavsurf.h — cavity surfaces for `render --cavities`: the boundary of
 * the space a probe sweeps in a void or a tunnel, as a triangle mesh.
 *
 * Both build the same implicit function on a grid of step `spacing` (Å)
 * that covers the cavity only, F(x) = max_i (R_i - |x - c_i|) over a set of
 * balls (c_i, R_i) that lie inside the probe-swept space, and contour it at
 * F = 0 (viz/isosurf.h):
 *  - a void: the probe centres that fit are the grid points outside every
 *    inflated atom (radii already include the probe) and inside one of the
 *    void's tetrahedra; a point c with clearance s(c) (distance to the
 *    nearest inflated atom, capped at 2 Å) contributes the ball of radius
 *    probe + s(c): every probe centred within s(c) of c fits too, so that
 *    ball is swept.  With no grid point inside (a void smaller than the
 *    step) the void's own deepest ball (centre, probe + clearance) stands in.
 *  - a tunnel: the probes along its centreline, each of its clearance radius,
 *    resampled at half a grid step.
 * So the surface lies inside the exact one and converges to it as the step
 * shrinks; balls inside a larger one are skipped (an exact test).
 *
 * Ownership: the results are caller-owned meshes (viz/isosurf.h); inputs
 * are only read.
 */
#ifndef MM_VIZ_CAVSURF_H
#define MM_VIZ_CAVSURF_H

#include <stddef.h>

#include "core/err.h"
#include "viz/isosurf.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Grid step of the cavity surfaces (Å) unless told otherwise. */
#define MM_CAVSURF_SPACING 0.4

/* Void surface.  Atoms: n centres xyz[3n], radii r[n] that include the
 * probe; the void: ntets tetrahedra (12 corner coordinates each), its
 * deepest point centre[3] and clearance.  MM_EINVAL, MM_ENOMEM. */
int mm_cavsurf_void(size_t n, const double *xyz, const double *r, size_t ntets,
                    const double *tets, const double centre[3], double clearance,
                    double probe, double spacing, mm_isosurf_mesh *out, mm_err *err);

/* Tunnel surface: the centreline's n points xyz[3n] with probe radii r[n]. */
int mm_cavsurf_tube(size_t n, const double *xyz, const double *r, double spacing,
                    mm_isosurf_mesh *out, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
