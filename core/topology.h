/* core/topology.h — Betti numbers of a union of balls and its voids, read
 * off the zero alpha-shape K (core/alpha.h) and the regular triangulation.
 *
 *   β0 = components of K: union-find over K's vertices and edges (hidden
 *        spheres lie inside other balls and add nothing);
 *   β2 = (components of the complement) − 1, the complement's pieces being
 *        the finite cells not in K plus one piece for the whole infinite side
 *        (every infinite cell is outside), glued across facets not in K
 *        (Alexander duality);
 *   β1 = β0 + β2 − χ with χ = V − E + F − T.
 *
 * A void is one bounded component of the complement, given by its cells
 * (indices into the mm_alpha_view cells).  Voids are numbered in ascending
 * order of their lowest cell index — since cells are sorted by their sphere
 * indices, that is by the lexicographically smallest lining tetrahedron —
 * and each void's cells are ascending.  With fewer than 3 dimensions there
 * are no cells and no voids.
 *
 * Ownership: an mm_topology owns its arrays; mm_topology_free releases
 * everything.  It does not refer to the mm_alpha it came from, but its cell
 * indices only mean something together with that mm_alpha.
 */
#ifndef MM_CORE_TOPOLOGY_H
#define MM_CORE_TOPOLOGY_H

#include <stddef.h>

#include "core/api.h"
#include "core/alpha.h"
#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_topology {
    long beta0, beta1, beta2;
    long euler;                  /* χ = V − E + F − T of the shape */
    size_t n_components;         /* = beta0, as a size */
    size_t n_voids;              /* = beta2, as a size */
    size_t *void_start;          /* n_voids + 1 offsets into void_cells */
    size_t *void_cells;          /* void v is void_cells[void_start[v] ..
                                    void_start[v + 1]) */
    size_t *component;           /* n_spheres: the component of the union
                                    each sphere's ball is in, 0 .. beta0 − 1,
                                    numbered by lowest sphere index.  A
                                    sphere outside the shape (hidden or
                                    exterior, see core/alpha.h) lies inside
                                    the union of the others and gets the
                                    component of the lowest-index shape
                                    sphere its ball overlaps (or
                                    MM_TOPOLOGY_NONE if none does) */
} mm_topology;

#define MM_TOPOLOGY_NONE ((size_t)-1)

/* Computes the topology of the shape a.  *out is the caller's, set only on
 * success; free it with mm_topology_free.  Errors: MM_ENOMEM, MM_EINTERNAL
 * (an inconsistent complex). */
MM_API int mm_topology_compute(const mm_alpha *a, mm_topology **out, mm_err *err);

/* Convenience: builds the alpha-shape of n spheres (see mm_alpha_create),
 * computes its topology and frees the shape. */
MM_API int mm_topology_of_spheres(size_t n, const double *xyz, const double *r,
                           mm_topology **out, mm_err *err);

/* Releases t and its arrays; accepts NULL. */
MM_API void mm_topology_free(mm_topology *t);

#ifdef __cplusplus
}
#endif

#endif
