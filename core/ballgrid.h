/* core/ballgrid.h — a uniform grid over a set of balls, to find the balls
 * near a point (used by core/voids to check a candidate centre of the
 * widest free ball against every ball, not only its void's own spheres, and
 * by core/topology to place hidden spheres).
 *
 * Ownership: the grid keeps pointers to the caller's xyz and r arrays
 * (which must outlive it) and owns its own index arrays.  Queries do not
 * modify the grid; results come in a fixed (grid) order.
 */
#ifndef MM_CORE_BALLGRID_H
#define MM_CORE_BALLGRID_H

#include <stddef.h>

#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_ballgrid mm_ballgrid;

/* Grids the n balls (centres xyz[3i..], radii r[i]); a ball with
 * skip[i] != 0 is left out (skip may be NULL).  *out is the caller's, set
 * only on success. */
int mm_ballgrid_create(size_t n, const double *xyz, const double *r,
                       const unsigned char *skip, mm_ballgrid **out,
                       mm_err *err);

/* Writes to out (room for n indices) the balls whose surface comes closer
 * than reach to p, i.e. |c − p| − r < reach, and returns their number. */
size_t mm_ballgrid_near(const mm_ballgrid *g, const double p[3],
                        double reach, size_t *out);

/* Signed distance from p to the union: min over balls of |c − p| − r
 * (exact outside the union, negative inside); HUGE_VAL with no ball.
 * work needs room for n indices. */
double mm_ballgrid_distance(const mm_ballgrid *g, const double p[3],
                            size_t *work);

void mm_ballgrid_free(mm_ballgrid *g);

#ifdef __cplusplus
}
#endif

#endif
