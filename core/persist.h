/* core/persist.h — the persistence diagram of the weighted alpha filtration
 * of the regular triangulation core/alpha builds.
 *
 * Every finite simplex of the regular triangulation of the spheres (weighted
 * points: centre, weight r², r being the radius the caller gave, probe
 * included) gets GUDHI's weighted AlphaComplex filtration value: the squared
 * radius ρ of its smallest orthogonal sphere (−r² for a vertex) when it is
 * not attached, else the lowest value of its cofaces (a simplex is attached
 * when the extra vertex of a coface lies strictly inside its orthogonal
 * sphere).  Growing every ball as r(α)² = r² + α, the simplices with value
 * ≤ α form the alpha complex at α, homotopy equivalent to the union of the
 * grown balls; α = 0 is the zero alpha-shape.
 *
 * Pairs over Z2 in dimensions 0 (union-find over edges), 2 (union-find over
 * the complement: cells plus the outside, joined across triangles in
 * decreasing order, Alexander duality) and 1 (column reduction of the
 * triangles that do not split the complement).  How and why: HACKING.md,
 * "Persistence and pockets".
 *
 * Simplex ids: vertices 0 .. n_vertices−1 (vert[] gives the sphere), then
 * the triangulation's edges (view.tri_edges order), then triangles (tri[]),
 * then the cells (view.cells order).
 *
 * Ownership: an mm_persist owns its arrays; it needs the mm_alpha it came
 * from (full mode, not lean) only to be made, but its ids only mean
 * something together with it.
 */
#ifndef MM_CORE_PERSIST_H
#define MM_CORE_PERSIST_H

#include <stddef.h>

#include "core/api.h"
#include "core/alpha.h"
#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MM_PERSIST_NONE ((size_t)-1)

typedef struct mm_persist_pair {
    int dim;                 /* 0, 1 or 2 */
    double birth, death;     /* filtration values α (Å², squared-radius growth) */
    size_t birth_simplex;    /* simplex id whose entry creates the class */
    size_t death_simplex;    /* simplex id whose entry kills it */
} mm_persist_pair;

typedef struct mm_persist {
    size_t n_vertices, n_edges, n_triangles, n_cells;
    size_t n_simplices;      /* the sum */
    double *value;           /* n_simplices filtration values */
    size_t *rank;            /* n_simplices: position in the filtration order
                                (value, then dimension, then id) */
    size_t *vert;            /* n_vertices sphere indices, ascending */
    size_t *tri;             /* 3 * n_triangles sphere indices, ascending */
    size_t *tri_cells;       /* 2 * n_triangles: the cells on both sides
                                (MM_ALPHA_INFINITE for the outside) */
    size_t *facet_tri;       /* 4 * n_cells: triangle index (0-based among
                                triangles) of facet k of cell c */
    size_t n_pairs;          /* finite pairs with death > birth, sorted by
                                dimension, birth, death, ids */
    mm_persist_pair *pairs;
    size_t *cell_pair;       /* n_cells: the dimension-2 pair this cell
                                kills, or MM_PERSIST_NONE */
    long n_essential[3];     /* classes that never die (1, 0, 0 in 3-D) */
} mm_persist;

/* The diagram of a's triangulation; a must be full mode (not
 * MM_ALPHA_LEAN).  With fewer than 3 dimensions only dimension 0 is
 * computed (over the triangulation's vertices and edges).  *out is the
 * caller's, set only on success; free with mm_persist_free.
 * Errors: MM_EINVAL (lean mode), MM_ENOMEM, MM_EINTERNAL. */
MM_API int mm_persist_compute(const mm_alpha *a, mm_persist **out, mm_err *err);

/* The sphere indices of simplex id into v[0..dim]; returns its dimension
 * (−1 for a bad id). */
MM_API int mm_persist_simplex(const mm_persist *p, const mm_alpha *a, size_t id,
                              size_t v[4]);

/* The probe radius (Å) equivalent to growth alpha for the spheres of a
 * simplex: for each vertex i, sqrt(R_i² + alpha) − (R_i − probe), R_i its
 * (inflated) radius, so that a probe of that radius around the bare atom of
 * radius R_i − probe reaches as far as the grown ball.  *mean is the mean
 * over the simplex's vertices, *spread max − min (0 for equal radii: the
 * conversion is then exact).  Growth below −R_i² counts as −(R_i − probe). */
MM_API void mm_persist_probe(const mm_persist *p, const mm_alpha *a, size_t id, double alpha,
                             double probe, double *mean, double *spread);

/* Releases p; accepts NULL. */
MM_API void mm_persist_free(mm_persist *p);

#ifdef __cplusplus
}
#endif

#endif
