/* core/kdtree.h — a static 3-D k-d tree for nearest-neighbour queries.
 *
 * Built once over n points (O(n log n) expected), then queried read-only:
 * nearest neighbour, k nearest, all points within a radius.  Queries do not
 * modify the tree, so several threads may query one tree at once.
 *
 * Ownership: mm_kdtree_create copies the points; the caller frees the tree
 * with mm_kdtree_free.  mm_kdtree_hits is a caller-owned growable result
 * buffer, reusable across queries, released with mm_kdtree_hits_free.
 *
 * Determinism: indices refer to the caller's point order; ties in distance
 * are always broken by the smaller index, and every result list is sorted by
 * (squared distance, index), so results do not depend on the tree layout.
 * Distances are returned squared (no sqrt rounding in comparisons).
 */
#ifndef MM_CORE_KDTREE_H
#define MM_CORE_KDTREE_H

#include <stddef.h>

#include "core/api.h"
#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_kdtree mm_kdtree;

/* A result list: idx[i] and d2[i] for i < n, capacity cap (internal). */
typedef struct mm_kdtree_hits {
    size_t *idx;
    double *d2;
    size_t n, cap;
} mm_kdtree_hits;

/* Builds a tree over xyz[3*i .. 3*i+2], i < n (n may be 0).  Coordinates
 * must be finite (MM_EINVAL otherwise).  *out is set only on success. */
MM_API int mm_kdtree_create(size_t n, const double *xyz, mm_kdtree **out,
                     mm_err *err);

/* Frees the tree; accepts NULL. */
MM_API void mm_kdtree_free(mm_kdtree *tree);

/* Number of points in the tree. */
MM_API size_t mm_kdtree_size(const mm_kdtree *tree);

/* Index of the point nearest to q (the smallest index among equally near
 * points) and its squared distance in *d2 (may be NULL); -1 when the tree is
 * empty. */
MM_API long mm_kdtree_nearest(const mm_kdtree *tree, const double q[3], double *d2);

/* The min(k, n) nearest points to q, closest first (ties by index), into
 * idx[] and d2[] (caller-owned, k entries each, both required).  Returns how
 * many were written (0 for an empty tree or k == 0). */
MM_API size_t mm_kdtree_knn(const mm_kdtree *tree, const double q[3], size_t k,
                     size_t *idx, double *d2);

/* Every point with squared distance <= r*r from q, into hits (previous
 * contents are replaced), sorted by (d2, index).  Returns MM_OK or
 * MM_ENOMEM (hits then holds a partial list; still free it). */
MM_API int mm_kdtree_radius(const mm_kdtree *tree, const double q[3], double r,
                     mm_kdtree_hits *hits, mm_err *err);

/* Releases the buffers of hits (not hits itself) and zeroes it; accepts NULL
 * and a zeroed struct. */
MM_API void mm_kdtree_hits_free(mm_kdtree_hits *hits);

#ifdef __cplusplus
}
#endif

#endif
