/* core/alpha.h — the regular triangulation and the zero alpha-shape of a
 * set of spheres (the CGAL adapter, implemented in core/alpha.cpp).
 *
 * Sphere i is the weighted point (xyz[3i..3i+2], r[i]²).  The zero
 * alpha-shape is the subcomplex of the regular (weighted Delaunay)
 * triangulation made of the simplices whose smallest orthogonal sphere has a
 * non-positive squared radius (CGAL's Fixed_alpha_shape_3 at α = 0: every
 * simplex not classified EXTERIOR).  It is homotopy equivalent to the union
 * of the balls.
 *
 * Every simplex is given by the indices of its input spheres in ascending
 * order, and every list is in lexicographic order of those tuples (but the
 * lean mode's spanning forest of edges, which is in no particular order),
 * so the same input gives the same arrays whatever CGAL does inside.
 *
 * A sphere that is not a vertex of the regular triangulation is HIDDEN
 * (redundant): its power cell is empty, so its ball lies inside the union of
 * the others — the second copy of a duplicate (the lower index is kept), a
 * smaller concentric ball, or a small ball buried among larger ones.  (A
 * ball inside another is not always hidden: it stays a vertex when its
 * power cell is not empty, which changes nothing topologically.)  Hidden
 * spheres appear in no simplex.
 *
 * When the non-hidden centres span less than 3 dimensions (0–3 spheres,
 * collinear or coplanar centres) there are no cells; the shape's vertices,
 * edges and triangles are still given (classified here by the same exact
 * predicates CGAL uses), and the complement of the union is connected.
 *
 * Ownership: an mm_alpha owns everything the view points to except xyz and
 * r, which are the caller's input arrays (not copied, see HACKING.md) and
 * must stay unchanged until mm_alpha_free.
 * The other pointers stay valid until mm_alpha_free.  An mm_alpha is
 * immutable after creation: several threads may read it.
 */
#ifndef MM_CORE_ALPHA_H
#define MM_CORE_ALPHA_H

#include <stddef.h>

#include "core/api.h"
#include "core/err.h"
#include "core/spheres.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Per-sphere status. */
enum {
    MM_ALPHA_HIDDEN = 0,   /* redundant: not a vertex of the triangulation */
    MM_ALPHA_VERTEX = 1,   /* a vertex of the triangulation and of the shape */
    MM_ALPHA_EXTERIOR = 2  /* a vertex of the triangulation left out of the
                              shape: a small ball whose centre lies in a
                              neighbour's power cell and whose edges are all
                              out; its ball then lies inside the union of the
                              others, like a hidden one */
};

/* cell_neighbors value for the infinite side of a hull facet. */
#define MM_ALPHA_INFINITE ((size_t)-1)
/* cell_neighbors value, lean mode only, for a cell of the shape that is not
 * listed (the facet between them is then in the shape). */
#define MM_ALPHA_UNLISTED ((size_t)-2)

typedef struct mm_alpha mm_alpha;

typedef struct mm_alpha_view {
    size_t n_spheres;
    const double *xyz;             /* 3 * n_spheres, the caller's input */
    const double *r;               /* n_spheres radii */
    int dim;                       /* dimension of the triangulation: -1 (no
                                      sphere), 0, 1, 2 or 3 */
    const unsigned char *status;   /* n_spheres MM_ALPHA_* values */
    size_t n_hidden;               /* spheres with status MM_ALPHA_HIDDEN */

    /* The zero alpha-shape. */
    size_t n_vertices;
    const size_t *vertices;        /* n_vertices sphere indices, ascending */
    size_t n_edges;
    const size_t *edges;           /* 2 * n_edges (lean mode in 3D: only a
                                      spanning forest of the shape's edges,
                                      enough for its components) */
    size_t n_shape_edges;          /* edges of the shape, always the count */
    size_t n_triangles;
    const size_t *triangles;       /* 3 * n_triangles */
    size_t n_tetrahedra;
    const size_t *tetrahedra;      /* 4 * n_tetrahedra */

    /* Every finite edge of the regular triangulation (in the shape or not),
     * e.g. to join the shape's components by the shortest edges. */
    size_t n_tri_edges;
    const size_t *tri_edges;       /* 2 * n_tri_edges */

    /* The finite cells of the regular triangulation (dim == 3 only). */
    size_t n_cells;
    const size_t *cells;           /* 4 * n_cells sphere indices, ascending;
                                      facet k of cell c is the triangle
                                      opposite cells[4c + k] */
    const size_t *cell_neighbors;  /* 4 * n_cells: the cell across facet k,
                                      or MM_ALPHA_INFINITE */
    const unsigned char *cell_in_shape;   /* n_cells: 1 if the tetrahedron
                                             is in the shape */
    const unsigned char *facet_in_shape;  /* 4 * n_cells: 1 if facet k's
                                             triangle is in the shape */
    const unsigned char *cell_edge_in;    /* n_cells: bit e set when edge e
                                             of the cell is in the shape,
                                             edges in the order 01 02 03 12
                                             13 23 of its four spheres */
} mm_alpha_view;

/* Builds the regular triangulation and the zero alpha-shape of n spheres
 * (xyz: 3n coordinates, r: n radii >= 0, both finite; n may be 0; both
 * arrays are kept, not copied, and must outlive the result).
 * *out is the caller's, set only on success; free it with mm_alpha_free.
 * Errors: MM_EINVAL (negative or non-finite value), MM_ENOMEM,
 * MM_EINTERNAL (an exception from CGAL). */
MM_API int mm_alpha_create(size_t n, const double *xyz, const double *r,
                    mm_alpha **out, mm_err *err);

/* Flags of mm_alpha_create_flags. */
#define MM_ALPHA_LEAN 1u  /* for topology, voids and track, in 3 dimensions:
                             the counts of the shape's simplices are exact
                             but the only lists are the vertices, a spanning
                             forest of its edges, and the cells of the voids
                             (finite cells not in the shape that the
                             complement does not join to the infinite side),
                             with their adjacency (MM_ALPHA_UNLISTED across
                             the shape); triangles, tetrahedra and tri_edges
                             are NULL (why it is faster: HACKING.md). */
#define MM_ALPHA_EDGES 2u /* for the hierarchy, in 3 dimensions: the vertices,
                             every edge of the shape and tri_edges as without
                             flags, but no triangles, tetrahedra or cells
                             (NULL, counted 0): what a merge candidate needs,
                             without the cell sort and edge masks */

/* mm_alpha_create with flags (0: everything, as mm_alpha_create). */
MM_API int mm_alpha_create_flags(size_t n, const double *xyz, const double *r,
                          unsigned flags, mm_alpha **out, mm_err *err);

/* For benchmarks: builds and frees only the regular triangulation of the
 * n spheres (the weighted points and CGAL's insertion, what every use of
 * this module pays at least) and sets *seconds to its CPU time.  Same inputs and errors as
 * mm_alpha_create. */
MM_API int mm_alpha_bench_triangulate(size_t n, const double *xyz, const double *r,
                               double *seconds, mm_err *err);

/* Fills *view with pointers into a (owned by a). */
MM_API void mm_alpha_get_view(const mm_alpha *a, mm_alpha_view *view);

/* Releases a and everything its views point to (not the caller's xyz and r); accepts NULL. */
MM_API void mm_alpha_free(mm_alpha *a);

#ifdef __cplusplus
}
#endif

#endif
