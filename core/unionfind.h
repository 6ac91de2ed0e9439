/* core/unionfind.h — the one union-find the library uses (components of
 * the alpha-shape, of its complement, of the hierarchy's candidate graph,
 * of the matcher's groups).  The caller owns the parent array (parent[i]
 * = i initially).  The root of a set is always its lowest index, so sets
 * numbered by their root are numbered by their lowest member. */
#ifndef MM_CORE_UNIONFIND_H
#define MM_CORE_UNIONFIND_H

#include "core/api.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

static inline size_t mm_uf_find(size_t *parent, size_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

/* Joins the sets of a and b; returns 1 when they were apart. */
static inline int mm_uf_union(size_t *parent, size_t a, size_t b)
{
    a = mm_uf_find(parent, a);
    b = mm_uf_find(parent, b);
    if (a == b)
        return 0;
    if (a < b)
        parent[b] = a;
    else
        parent[a] = b;
    return 1;
}

#ifdef __cplusplus
}
#endif

#endif
