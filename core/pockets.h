/* core/pockets.h — open pockets of a union of balls: empty space whose
 * mouths to the outside are narrower than its inside (CASTp's pockets,
 * Edelsbrunner, Facello & Liang 1998), read off the dimension-2
 * persistence of the weighted alpha filtration (core/persist.h).
 *
 * The spheres are the atoms inflated by the probe (the solvent-accessible
 * model), so "empty" means "not in the zero alpha-shape".  Growing the
 * balls (α > 0) closes mouths before it fills the space behind them: the
 * moment a mouth triangle closes, the empty cells behind it become a void
 * (a dimension-2 class is born at the mouth's value b) and that void fills
 * at d, the value of its latest cell.  A pocket is such a class with
 * b > 0 (open at the probe), d > b, whose space at α = 0 is joined to the
 * outside, and whose inside is wider than its mouth by at least
 * min_persistence Å of probe radius.  Its cells are the empty cells of the
 * class at its birth, which may contain smaller pockets (parent links the
 * smallest pocket that contains another), plus the crevices (narrower than
 * the mouth) that join those cells afterwards.  Rule and conversion to probe
 * radii: HACKING.md, "Persistence and pockets".
 *
 * Ownership: an mm_pockets owns its pockets and every array they point
 * to; it keeps no pointer to the mm_alpha or mm_persist.
 */
#ifndef MM_CORE_POCKETS_H
#define MM_CORE_POCKETS_H

#include <stddef.h>

#include "core/api.h"
#include "core/alpha.h"
#include "core/err.h"
#include "core/persist.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_pocket_opts {
    double probe;            /* Å the spheres were inflated by (for the
                                conversion of α to probe radii) */
    double min_persistence;  /* Å: inside radius − mouth radius at least
                                this (default 0.2) */
} mm_pocket_opts;

/* The defaults (probe 1.4, min_persistence 0.2). */
MM_API void mm_pocket_opts_default(mm_pocket_opts *o);

typedef struct mm_pocket_mouth {
    size_t n_triangles;      /* open triangles of the triangulation */
    double area;             /* Å², of those triangles (between atom centres) */
    double alpha;            /* growth at which the mouth closes */
    double radius;           /* Å: the largest probe that passes through it
                                (α converted, see mm_persist_probe) */
} mm_pocket_mouth;

typedef struct mm_pocket {
    size_t pair;             /* index into mm_persist.pairs (dimension 2) */
    size_t parent;           /* index of the smallest pocket containing it,
                                or MM_PERSIST_NONE */
    double birth, death;     /* α: the mouths close, the space fills */
    double mouth_radius;     /* Å: probe radius at which the mouths close */
    double fill_radius;      /* Å: probe radius at which the space fills */
    double spread;           /* Å: largest max − min of the per-atom
                                conversions (0 for equal radii) */
    double persistence;      /* Å: fill_radius − mouth_radius */
    size_t n_cells;
    size_t *cells;           /* ascending cell indices of the mm_alpha_view */
    size_t n_mouths;
    mm_pocket_mouth *mouths; /* widest first */
    double mouth_area;       /* Å², of all its mouths */
    double narrowest_mouth;  /* Å: radius of its narrowest mouth (the last
                                of mouths; mouth_radius is the widest's) */
    double sa_volume;        /* Å³, empty space of the probe-centre
                                (solvent-accessible) model: the sum of the
                                cells' shares (mm_ballvol_cell), exact for a
                                whole component of the complement, here up
                                to the shares cut off at the mouths */
    double sa_area;          /* Å² of the ball surfaces bounding it */
    double ms_volume;        /* Å³ molecular-surface model: NAN (not
                                computed here yet) */
    double ms_area;          /* Å²: NAN likewise */
    double depth;            /* Å: how far from the mouths' centroid a probe
                                centre reaches: the largest distance from
                                it to a free point of the pocket among its
                                cells' power vertices and the points where
                                three inflated spheres meet on their power
                                edges (the corners of its SA surface) */
    double mouth_centre[3];  /* area-weighted centroid of the mouths'
                                triangles */
    double deepest[3];       /* that deepest probe-centre position */
    size_t n_lining;
    size_t *lining;          /* ascending sphere indices of the shape that
                                are corners of its cells */
} mm_pocket;

typedef struct mm_pockets {
    size_t n;
    mm_pocket *pockets;      /* ranked: persistence descending, then volume */
} mm_pockets;

/* Pockets of a (full mode) from its diagram p.  *out is the caller's, set
 * only on success; free with mm_pockets_free.
 * Errors: MM_EINVAL (p not of a), MM_ENOMEM. */
MM_API int mm_pockets_compute(const mm_alpha *a, const mm_persist *p, const mm_pocket_opts *o,
                              mm_pockets **out, mm_err *err);

/* Releases ps and its pockets; accepts NULL. */
MM_API void mm_pockets_free(mm_pockets *ps);

#ifdef __cplusplus
}
#endif

#endif
