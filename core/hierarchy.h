/* core/hierarchy.h — the hierarchy of spheres (README.md, `molmorph hierarchy`).
 *
 * Level 0 is the input spheres.  Level k+1 merges pairs of level-k spheres
 * along the edges of level k's zero alpha-shape (plus the shortest
 * triangulation edges that join its components, and for a sphere hidden
 * inside others its nearest visible neighbour), greedily by the radius of
 * the smallest sphere enclosing both, smaller first; a merged pair becomes
 * the smallest sphere enclosing both, an unmatched sphere carries over as a
 * copy of itself.  The last level holds one sphere, the root.  Every parent
 * encloses its children, so the union grows monotonically up the levels.
 *
 * Every node knows the level-0 spheres below it as a contiguous range of
 * h->leaves.  Signatures (β1, β2 of the union of those level-0 spheres)
 * are computed top-down by mm_hierarchy_signatures and not below a node
 * whose β1 = β2 = 0 (its descendants are then marked not computed and
 * count as 0, 0).
 *
 * Ownership: the hierarchy owns all its arrays; mm_hierarchy_free releases
 * them.  It keeps no pointer to the input spheres.
 */
#ifndef MM_CORE_HIERARCHY_H
#define MM_CORE_HIERARCHY_H

#include <stddef.h>

#include "core/api.h"
#include "core/err.h"
#include "core/spheres.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MM_HNONE ((size_t)-1)

typedef struct mm_hnode {
    double c[3], r;         /* the sphere */
    size_t parent;          /* index in the next level; MM_HNONE at the root */
    size_t child[2];        /* indices in the previous level; MM_HNONE where
                               absent (level 0 has none, a carried-over
                               sphere has one) */
    size_t leaf_first;      /* its level-0 spheres are leaves[leaf_first ..] */
    size_t leaf_count;
    double volume;          /* sum of the level-0 ball volumes below (Å³) */
    long beta1, beta2;      /* signature; 0, 0 when not computed */
    int sig_computed;       /* 1 when beta1/beta2 were computed exactly */
} mm_hnode;

typedef struct mm_hierarchy {
    size_t nlevels;         /* levels 0 .. nlevels-1; the last has 1 node */
    size_t *count;          /* nodes per level */
    mm_hnode **level;       /* level[k][i] */
    size_t *leaves;         /* permutation of the level-0 indices */
    size_t n_signatures;    /* how many signatures were computed */
} mm_hierarchy;

/* Builds the levels (no signatures yet).  The spheres need n >= 1. */
MM_API int mm_hierarchy_build(const mm_spheres *s, mm_hierarchy **out, mm_err *err);

/* Computes the signatures top-down from the root (see above). */
MM_API int mm_hierarchy_signatures(mm_hierarchy *h, mm_err *err);

/* The spheres of level k (atom[i] = MM_NO_ATOM except at level 0, where it
 * is the level-0 index). */
MM_API int mm_hierarchy_level_spheres(const mm_hierarchy *h, size_t k, mm_spheres **out,
                                      mm_err *err);

/* The smallest sphere enclosing spheres a and b. */
MM_API void mm_hierarchy_enclose(const double *ca, double ra, const double *cb, double rb,
                          double *c, double *r);

/* The same tree on new positions, as for the next frame of a trajectory:
 * level 0 takes s's spheres (s->n must equal h->count[0]; same order) and
 * every parent becomes again the smallest sphere enclosing its children.
 * Signatures are left as they were.  MM_OK, or MM_EINVAL when the counts
 * differ (h unchanged). */
MM_API int mm_hierarchy_refit(mm_hierarchy *h, const mm_spheres *s, mm_err *err);

/* Releases h and all its levels; accepts NULL. */
MM_API void mm_hierarchy_free(mm_hierarchy *h);

#ifdef __cplusplus
}
#endif

#endif
