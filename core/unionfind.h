/* core/unionfind.h — the one union-find of the library: the shape's and
 * the complement's components (core/topology.c, and core/alpha.cpp's lean
 * mode, which keeps 32-bit indices to halve the arrays it holds for every
 * sphere and cell), the hierarchy's candidate graph (core/hierarchy.c) and
 * the matcher's groups (core/match_refine.c).  The caller owns the parent
 * array and sets parent[i] = i for every element first.  mm_uf_union
 * always makes the lower root the parent, so the root of a set is its
 * lowest index and sets numbered by their root are numbered by their
 * lowest member; a caller that links roots itself must keep that rule. */
#ifndef MM_CORE_UNIONFIND_H
#define MM_CORE_UNIONFIND_H

#include "core/api.h"

#include <stddef.h>
#include <stdint.h>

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

/* The same on 32-bit indices. */
static inline uint32_t mm_uf_find32(uint32_t *parent, uint32_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

static inline int mm_uf_union32(uint32_t *parent, uint32_t a, uint32_t b)
{
    a = mm_uf_find32(parent, a);
    b = mm_uf_find32(parent, b);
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
