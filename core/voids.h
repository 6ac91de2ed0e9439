/* core/voids.h — measures the voids (bounded components of the complement of
 * the union of balls) that core/topology found.
 *
 * Void k here is void k of the mm_topology (ascending lowest cell index,
 * i.e. ordered by the lexicographically smallest lining tetrahedron).
 * For each void:
 *   - lining: the spheres that are vertices of its cells, ascending (the CLI
 *     maps them to atoms);
 *   - volume: the volume of EMPTY space in the void (inside its cells and
 *     outside every ball — not the volume of the tetrahedra), Å³;
 *   - area: the area of the ball surfaces bounding that space, Å²;
 *     (volume and area are the solvent-accessible (SA) model when the
 *     spheres include a probe radius: the space of the probe's centre)
 *   - ms_volume, ms_area: the molecular-surface (MS) model, the space the
 *     probe sweeps (the SA space dilated by the probe ball) and its
 *     boundary (core/msvol.h); equal to volume and area at probe 0;
 *   - clearance: the radius of the largest ball found to fit in the void,
 *     and `deepest`, its centre (a point of the void at distance clearance
 *     from every ball surface);
 *   - centre: that same point — unlike a centroid, which falls outside a
 *     bent void, it is always inside the void, and a ball of radius
 *     `clearance` there is one that really fits.
 *
 * Volume and area are exact (up to rounding; nothing is sampled); the
 * clearance is a lower bound of the exact value.  Deterministic: same
 * input, same numbers.  How they are computed and what they were checked
 * against: HACKING.md, "Algorithms: void volume, area and clearance".
 *
 * Ownership: an mm_voids owns its voids and their lining arrays; it does not
 * keep pointers to the mm_alpha or mm_topology it was computed from.
 */
#ifndef MM_CORE_VOIDS_H
#define MM_CORE_VOIDS_H

#include <stddef.h>

#include "core/api.h"
#include "core/alpha.h"
#include "core/err.h"
#include "core/topology.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The probe radius (Å) that `molmorph voids`, `track` and the Python
 * package use unless told otherwise: water, as CASTp counts cavities, so
 * that a void is a cavity that holds a water molecule.  The library's own
 * functions take the probe explicitly (mm_policy_default keeps probe 0:
 * the bare atom spheres). */
#define MM_DEFAULT_PROBE 1.4

typedef struct mm_void {
    size_t n_cells;        /* triangulation cells of the void */
    size_t n_lining;
    const size_t *lining;  /* n_lining sphere indices, ascending (points into
                              the owning mm_voids) */
    double volume;         /* Å³ of empty space */
    double area;           /* Å² of bounding surface */
    double centre[3];      /* = deepest (Å) */
    double clearance;      /* radius of the largest ball found inside (Å) */
    double deepest[3];     /* centre of that ball: a point of the void at
                              distance `clearance` from every ball (Å) */
    double ms_volume;      /* Å³ the probe sweeps (MS model; = volume at
                              probe 0) */
    double ms_area;        /* Å² of its molecular surface (= area at probe 0) */
    size_t ms_singular;    /* pieces where the probe's re-entrant surface
                              intersects itself and ms_* are not exact
                              (core/msvol.h) */
} mm_void;

typedef struct mm_voids {
    size_t n;
    mm_void *voids;        /* n voids, in the order of the mm_topology */
    size_t *lining_all;    /* storage of every void's lining */
} mm_voids;

/* Measures every void of t, which must come from a (full or lean mode).
 * *out is the caller's, set only on success; free it with mm_voids_free.
 * Errors: MM_EINVAL (t not from a), MM_ENOMEM. */
MM_API int mm_voids_compute(const mm_alpha *a, const mm_topology *t,
                     mm_voids **out, mm_err *err);

/* mm_voids_compute for spheres that include a probe of radius `probe` (Å,
 * >= 0, at most every radius): also fills each void's ms_volume, ms_area
 * (core/msvol.h).  mm_voids_compute is this with probe 0.
 * Errors: those of mm_voids_compute, MM_EINVAL (bad probe). */
MM_API int mm_voids_compute_probe(const mm_alpha *a, const mm_topology *t,
                                  double probe, mm_voids **out, mm_err *err);

/* 1 if a probe ball of radius `probe` (Å) fits in v, i.e. its clearance is
 * at least probe; 0 otherwise.  The spheres a void was computed from may
 * already include a probe radius (solvent-accessible model), in which case
 * every void fits that probe and probe here is an extra margin. */
MM_API int mm_void_probe_fits(const mm_void *v, double probe);

/* Releases v, its voids and their lining arrays; accepts NULL. */
MM_API void mm_voids_free(mm_voids *v);

#ifdef __cplusplus
}
#endif

#endif
