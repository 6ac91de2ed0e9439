/* core/tunnels.c — tunnels as the widest basis of H1 of the probe-centre
 * free space, read off the regular triangulation (see core/tunnels.h and
 * HACKING.md "Tunnels").
 *
 * Nodes: the cells not in the shape, 0 .. nc − 1, and the outside, nc (every
 * infinite cell, merged: the dual cell of the infinite vertex is a ball).
 * Edges: the facets not in the shape.  Relations: for every triangulation
 * edge not in the shape, the ring of facets around it.  A maximum spanning
 * tree (by facet width) turns every non-tree facet into a loop; reducing
 * the rings over Z2 with the narrowest facet as pivot leaves the non-pivot
 * facets, the widest basis of H1 = the tunnels.
 */
#include "core/tunnels.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/alpha.h"
#include "core/topology.h"
#include "core/unionfind.h"

#define NONE ((size_t)-1)

/* The free-space complex of one triangulation. */
typedef struct walk {
    mm_alpha_view v;
    const double *r;   /* atom radii (not inflated) */
    size_t nc, nf;     /* cells, facets */
    double *pv;        /* 3 * nc power vertices of the inflated spheres */
    size_t *fid;       /* 4 * nc: the facet id of facet k of cell c */
    size_t *fcell;     /* 2 * nf: its two nodes (the first is a finite cell) */
    unsigned char *fk; /* nf: its index in the first cell */
    unsigned char *ffree;
    double *fw;        /* nf widths (free facets only) */
    unsigned char *tree;
    size_t *parent, *pfacet, *depth; /* nc + 1: the spanning forest */
    size_t *nt;        /* nf: index among the non-tree free facets, or NONE */
    size_t nnt;
    size_t *nt_facet;  /* nnt facet ids, narrowest first */
    size_t *adj_start, *adj; /* nc + 2 offsets, free facets at each node */
} walk;

typedef struct wsort {
    double w;
    size_t id;
} wsort;

static int build_adjacency(walk *w);

void mm_tunnels_opts_default(mm_tunnels_opts *o)
{
    o->probe = 1.4;
    o->ring_tol = 1.0;
    o->shell_radius = 3.0;
}

static const double *ctr(const walk *w, size_t s)
{
    return w->v.xyz + 3 * s;
}

static double dist3(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/* The power vertex of cell c: equal power to its four inflated spheres.
 * Cramer's rule on the three difference equations, relative to the first
 * centre and in long double: nearly flat cells of symmetric rings are ill
 * conditioned. */
static void power_vertex(const walk *w, size_t c, double *x)
{
    const size_t *s = w->v.cells + 4 * c;
    const double *c0 = ctr(w, s[0]);
    long double a[3][3], b[3], w0 = (long double)w->v.r[s[0]] * w->v.r[s[0]];
    for (int k = 0; k < 3; k++) {
        const double *ck = ctr(w, s[k + 1]);
        long double wk = (long double)w->v.r[s[k + 1]] * w->v.r[s[k + 1]], n2 = 0;
        for (int d = 0; d < 3; d++) {
            a[k][d] = (long double)ck[d] - c0[d];
            n2 += a[k][d] * a[k][d];
        }
        b[k] = (n2 - wk + w0) / 2;
    }
    long double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                      - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                      + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    for (int d = 0; d < 3; d++) {
        long double m[3][3];
        memcpy(m, a, sizeof m);
        for (int k = 0; k < 3; k++)
            m[k][d] = b[k];
        x[d] = c0[d] + (double)((m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                                 - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                                 + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])) / det);
    }
}

/* The closest point to q on the segment a + t d, t in [0, tmax]
 * (tmax = INFINITY for a ray). */
static void closest_on(const double *a, const double *d, double tmax, const double *q,
                       double *x)
{
    double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], t = 0;
    if (dd > 0)
        t = ((q[0] - a[0]) * d[0] + (q[1] - a[1]) * d[1] + (q[2] - a[2]) * d[2]) / dd;
    t = t < 0 ? 0 : t > tmax ? tmax : t;
    for (int k = 0; k < 3; k++)
        x[k] = a[k] + t * d[k];
}

/* The three spheres of facet k of cell c, in ascending order. */
static void facet_spheres(const walk *w, size_t c, int k, size_t s[3])
{
    for (int i = 0, j = 0; i < 4; i++)
        if (i != k)
            s[j++] = w->v.cells[4 * c + i];
}

/* The outward unit normal of hull facet k of cell c (away from its apex). */
static void outward(const walk *w, size_t c, int k, double *nrm)
{
    size_t s[3];
    facet_spheres(w, c, k, s);
    const double *p0 = ctr(w, s[0]), *p1 = ctr(w, s[1]), *p2 = ctr(w, s[2]);
    const double *ap = ctr(w, w->v.cells[4 * c + k]);
    double u[3], v[3], len = 0, side = 0;
    for (int d = 0; d < 3; d++) {
        u[d] = p1[d] - p0[d];
        v[d] = p2[d] - p0[d];
    }
    nrm[0] = u[1] * v[2] - u[2] * v[1];
    nrm[1] = u[2] * v[0] - u[0] * v[2];
    nrm[2] = u[0] * v[1] - u[1] * v[0];
    for (int d = 0; d < 3; d++) {
        len += nrm[d] * nrm[d];
        side += nrm[d] * (ap[d] - p0[d]);
    }
    len = sqrt(len) * (side > 0 ? -1 : 1);
    for (int d = 0; d < 3; d++)
        nrm[d] /= len;
}

/* The width of facet f (largest probe along its power edge) and the point
 * where it is tightest; the spheres are its three and both apexes. */
static double facet_width(const walk *w, size_t f, double *at)
{
    size_t a = w->fcell[2 * f], b = w->fcell[2 * f + 1], s[5];
    int k = w->fk[f], ns = 4;
    double d[3], tmax = 1, best = INFINITY;
    facet_spheres(w, a, k, s);
    s[3] = w->v.cells[4 * a + k];
    if (b == w->nc) {
        outward(w, a, k, d);
        tmax = INFINITY;
    } else {
        for (int i = 0; i < 4; i++) {
            size_t t = w->v.cells[4 * b + i];
            if (t != s[0] && t != s[1] && t != s[2])
                s[ns++] = t;
        }
        for (int q = 0; q < 3; q++)
            d[q] = w->pv[3 * b + q] - w->pv[3 * a + q];
    }
    for (int i = 0; i < ns; i++) {
        double x[3];
        closest_on(w->pv + 3 * a, d, tmax, ctr(w, s[i]), x);
        double c = dist3(x, ctr(w, s[i])) - w->r[s[i]];
        if (c < best) {
            best = c;
            if (at)
                memcpy(at, x, sizeof x);
        }
    }
    return best;
}

/* Numbers the facets (each once, from the lower cell or the finite one). */
static int number_facets(walk *w)
{
    size_t nc = w->nc;
    w->fid = mm_alloc_array(nc, 4 * sizeof *w->fid);
    w->fcell = mm_alloc_array(nc, 8 * sizeof *w->fcell);
    w->fk = mm_alloc_array(nc, 4);
    w->ffree = mm_alloc_array(nc, 4);
    if (!w->fid || !w->fcell || !w->fk || !w->ffree)
        return MM_ENOMEM;
    for (size_t i = 0; i < 4 * nc; i++)
        w->fid[i] = NONE;
    for (size_t c = 0; c < nc; c++)
        for (int k = 0; k < 4; k++) {
            size_t nb = w->v.cell_neighbors[4 * c + k];
            if (w->fid[4 * c + k] != NONE)
                continue;
            size_t f = w->nf++;
            w->fid[4 * c + k] = f;
            w->fcell[2 * f] = c;
            w->fcell[2 * f + 1] = nb == MM_ALPHA_INFINITE ? nc : nb;
            w->fk[f] = (unsigned char)k;
            w->ffree[f] = !w->v.facet_in_shape[4 * c + k];
            if (nb != MM_ALPHA_INFINITE)
                for (int j = 0; j < 4; j++)
                    if (w->v.cell_neighbors[4 * nb + j] == c)
                        w->fid[4 * nb + j] = f;
        }
    return MM_OK;
}

static int cmp_wsort_desc(const void *x, const void *y)
{
    const wsort *a = x, *b = y;
    if (a->w != b->w)
        return a->w > b->w ? -1 : 1;
    return a->id < b->id ? -1 : a->id > b->id;
}

/* Widths of the free facets, and the maximum spanning forest (Kruskal). */
static int spanning_tree(walk *w, wsort **order, size_t *nfree)
{
    size_t nn = w->nc + 1, m = 0;
    size_t *uf = mm_alloc_array(nn, sizeof *uf);
    wsort *ws = mm_alloc_array(w->nf, sizeof *ws);
    w->fw = mm_calloc_array(w->nf, sizeof *w->fw);
    w->tree = mm_calloc_array(w->nf, 1);
    if (!uf || !ws || !w->fw || !w->tree) {
        free(uf);
        free(ws);
        return MM_ENOMEM;
    }
    for (size_t f = 0; f < w->nf; f++)
        if (w->ffree[f]) {
            w->fw[f] = facet_width(w, f, NULL);
            ws[m].w = w->fw[f];
            ws[m++].id = f;
        }
    qsort(ws, m, sizeof *ws, cmp_wsort_desc);
    for (size_t i = 0; i < nn; i++)
        uf[i] = i;
    for (size_t i = 0; i < m; i++) {
        size_t f = ws[i].id;
        if (mm_uf_union(uf, w->fcell[2 * f], w->fcell[2 * f + 1]))
            w->tree[f] = 1;
    }
    free(uf);
    *order = ws;
    *nfree = m;
    return MM_OK;
}

/* Parent, parent facet and depth of every node: breadth first from the
 * outside, then from each remaining node in index order. */
static int orient_tree(walk *w)
{
    size_t nn = w->nc + 1, *deg = mm_calloc_array(nn + 1, sizeof *deg), *adj = NULL, *queue = NULL;
    int rc = MM_ENOMEM;
    w->parent = mm_alloc_array(nn, sizeof *w->parent);
    w->pfacet = mm_alloc_array(nn, sizeof *w->pfacet);
    w->depth = mm_alloc_array(nn, sizeof *w->depth);
    if (!deg || !w->parent || !w->pfacet || !w->depth)
        goto fail;
    for (size_t f = 0; f < w->nf; f++)
        if (w->tree[f]) {
            deg[w->fcell[2 * f] + 1]++;
            deg[w->fcell[2 * f + 1] + 1]++;
        }
    for (size_t i = 0; i < nn; i++)
        deg[i + 1] += deg[i];
    adj = mm_alloc_array(deg[nn], sizeof *adj);
    queue = mm_alloc_array(nn, sizeof *queue);
    if (!adj || !queue)
        goto fail;
    for (size_t f = 0; f < w->nf; f++)
        if (w->tree[f])
            for (int e = 0; e < 2; e++)
                adj[deg[w->fcell[2 * f + e]]++] = f;
    for (size_t i = nn; i > 0; i--)
        deg[i] = deg[i - 1];
    deg[0] = 0;
    for (size_t i = 0; i < nn; i++)
        w->depth[i] = NONE;
    for (size_t k = 0; k < nn; k++) {
        size_t root = k == 0 ? w->nc : k - 1, head = 0, tail = 0;
        if (w->depth[root] != NONE)
            continue;
        w->depth[root] = 0;
        w->parent[root] = w->pfacet[root] = NONE;
        queue[tail++] = root;
        while (head < tail) {
            size_t x = queue[head++];
            for (size_t j = deg[x]; j < deg[x + 1]; j++) {
                size_t f = adj[j], y = w->fcell[2 * f] == x ? w->fcell[2 * f + 1]
                                                            : w->fcell[2 * f];
                if (w->depth[y] != NONE)
                    continue;
                w->depth[y] = w->depth[x] + 1;
                w->parent[y] = x;
                w->pfacet[y] = f;
                queue[tail++] = y;
            }
        }
    }
    rc = MM_OK;
fail:
    free(deg);
    free(adj);
    free(queue);
    return rc;
}

/* The non-tree free facets, narrowest first (order is widest first). */
static int index_nontree(walk *w, const wsort *order, size_t nfree)
{
    w->nt = mm_alloc_array(w->nf, sizeof *w->nt);
    w->nt_facet = mm_alloc_array(nfree, sizeof *w->nt_facet);
    if (!w->nt || !w->nt_facet)
        return MM_ENOMEM;
    for (size_t f = 0; f < w->nf; f++)
        w->nt[f] = NONE;
    for (size_t i = nfree; i > 0; i--) {
        size_t f = order[i - 1].id;
        if (!w->tree[f]) {
            w->nt[f] = w->nnt;
            w->nt_facet[w->nnt++] = f;
        }
    }
    return MM_OK;
}

static void walk_free(walk *w)
{
    free(w->pv);
    free(w->fid);
    free(w->fcell);
    free(w->fk);
    free(w->ffree);
    free(w->fw);
    free(w->tree);
    free(w->parent);
    free(w->pfacet);
    free(w->depth);
    free(w->nt);
    free(w->nt_facet);
    free(w->adj_start);
    free(w->adj);
}

/* Builds the whole complex of alpha shape a (dim 3). */
static int walk_build(walk *w, const mm_alpha *a, const double *r)
{
    wsort *order = NULL;
    size_t nfree = 0;
    memset(w, 0, sizeof *w);
    mm_alpha_get_view(a, &w->v);
    w->r = r;
    w->nc = w->v.n_cells;
    w->pv = mm_alloc_array(w->nc, 3 * sizeof *w->pv);
    if (!w->pv)
        return MM_ENOMEM;
    for (size_t c = 0; c < w->nc; c++)
        power_vertex(w, c, w->pv + 3 * c);
    int rc = number_facets(w);
    if (!rc)
        rc = spanning_tree(w, &order, &nfree);
    if (!rc)
        rc = orient_tree(w);
    if (!rc)
        rc = index_nontree(w, order, nfree);
    if (!rc)
        rc = build_adjacency(w);
    free(order);
    return rc;
}

/* ---- the rings around free edges, reduced over Z2 ---- */

typedef struct ring_entry {
    size_t a, b, f;
} ring_entry;

typedef struct column {
    size_t n;
    size_t *v;
} column;

static int cmp_size(const void *x, const void *y)
{
    size_t a = *(const size_t *)x, b = *(const size_t *)y;
    return a < b ? -1 : a > b;
}

static size_t ring_key(const ring_entry *x, int k)
{
    return k == 0 ? x->f : k == 1 ? x->b : x->a;
}

/* e sorted by (a, b, f), lexicographically: three stable counting
 * passes, least significant key first (the largest sort of the search;
 * keys are sphere and facet indices, so counting beats comparing). */
static int sort_ring(ring_entry *e, size_t n, size_t n_spheres, size_t nf)
{
    size_t range = n_spheres > nf ? n_spheres : nf;
    ring_entry *t = mm_alloc_array(n, sizeof *t), *from = e, *to = t;
    size_t *cnt = mm_alloc_array(range + 1, sizeof *cnt);
    if (!t || !cnt) {
        free(t);
        free(cnt);
        return MM_ENOMEM;
    }
    for (int k = 0; k < 3; k++) {
        memset(cnt, 0, (range + 1) * sizeof *cnt);
        for (size_t i = 0; i < n; i++)
            cnt[ring_key(&from[i], k) + 1]++;
        for (size_t i = 0; i < range; i++)
            cnt[i + 1] += cnt[i];
        for (size_t i = 0; i < n; i++)
            to[cnt[ring_key(&from[i], k)]++] = from[i];
        ring_entry *x = from;
        from = to;
        to = x;
    }
    if (from != e)
        memcpy(e, from, n * sizeof *e);
    free(t);
    free(cnt);
    return MM_OK;
}

/* Every (free edge, facet around it) pair, sorted. */
static int ring_entries(const walk *w, ring_entry **out, size_t *nout)
{
    static const int ev[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                 {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
    size_t n = 0, cap = 64;
    ring_entry *e = mm_alloc_array(cap, sizeof *e);
    if (!e)
        return MM_ENOMEM;
    for (size_t c = 0; c < w->nc; c++) {
        if (w->v.cell_in_shape[c])
            continue;
        const size_t *s = w->v.cells + 4 * c;
        for (int k = 0; k < 6; k++) {
            if (w->v.cell_edge_in[c] & (1u << k))
                continue;
            if (n + 2 > cap) {
                ring_entry *t = mm_realloc_array(e, cap, 2 * sizeof *e);
                if (!t)
                    return free(e), MM_ENOMEM;
                e = t;
                cap *= 2;
            }
            for (int j = 2; j < 4; j++) {
                e[n].a = s[ev[k][0]];
                e[n].b = s[ev[k][1]];
                e[n++].f = w->fid[4 * c + ev[k][j]];
            }
        }
    }
    if (sort_ring(e, n, w->v.n_spheres, w->nf))
        return free(e), MM_ENOMEM;
    *out = e;
    *nout = n;
    return MM_OK;
}

/* col ^= other (both sorted); returns MM_ENOMEM or MM_OK. */
static int xor_into(column *col, const column *other)
{
    size_t *v = mm_alloc_array(col->n + other->n, sizeof *v), n = 0, i = 0, j = 0;
    if (!v)
        return MM_ENOMEM;
    while (i < col->n || j < other->n) {
        if (j == other->n || (i < col->n && col->v[i] < other->v[j]))
            v[n++] = col->v[i++];
        else if (i == col->n || other->v[j] < col->v[i])
            v[n++] = other->v[j++];
        else
            i++, j++;
    }
    free(col->v);
    col->v = v;
    col->n = n;
    return MM_OK;
}

/* Reduces one ring (its non-tree facets, as a sorted column) against the
 * kept columns; keeps it when something is left. */
static int reduce_column(column *col, column *kept, size_t *nkept, size_t *owner)
{
    while (col->n && owner[col->v[0]] != NONE)
        if (xor_into(col, &kept[owner[col->v[0]]])) {
            free(col->v);
            return MM_ENOMEM;
        }
    if (!col->n) {
        free(col->v);
        return MM_OK;
    }
    owner[col->v[0]] = *nkept;
    kept[(*nkept)++] = *col;
    return MM_OK;
}

/* The reduced rings: owner[i] is the column whose pivot is non-tree facet
 * i (NONE for the facets no ring eliminates, the tunnels). */
typedef struct reduction {
    column *kept;
    size_t nkept;
    size_t *owner;
} reduction;

static void reduction_free(reduction *red)
{
    for (size_t k = 0; k < red->nkept; k++)
        free(red->kept[k].v);
    free(red->kept);
    free(red->owner);
}

static int reduce_rings(const walk *w, reduction *red)
{
    ring_entry *e = NULL;
    size_t ne = 0, nkept = 0, *owner = red->owner;
    column *kept = NULL;
    int rc = ring_entries(w, &e, &ne);
    if (rc)
        return rc;
    kept = red->kept = mm_alloc_array(ne / 2, sizeof *kept);
    rc = kept ? MM_OK : MM_ENOMEM;
    for (size_t i = 0; i < w->nnt; i++)
        owner[i] = NONE;
    for (size_t i = 0; i < ne && !rc;) {
        size_t j = i, n = 0;
        while (j < ne && e[j].a == e[i].a && e[j].b == e[i].b)
            j++;
        column col = {0, mm_alloc_array(j - i, sizeof(size_t))};
        if (!col.v) {
            rc = MM_ENOMEM;
            break;
        }
        for (size_t k = i; k < j; k++)
            if ((k == i || e[k].f != e[k - 1].f) && w->nt[e[k].f] != NONE)
                col.v[n++] = w->nt[e[k].f];
        col.n = n;
        qsort(col.v, n, sizeof *col.v, cmp_size);
        rc = reduce_column(&col, kept, &nkept, owner);
        red->nkept = nkept;
        i = j;
    }
    free(e);
    return rc;
}

/* ---- one tunnel from one surviving facet ---- */

/* Clearance at x among the listed spheres. */
static double clearance(const walk *w, const double *x, const size_t *s, int ns)
{
    double best = INFINITY;
    for (int i = 0; i < ns; i++) {
        double c = dist3(x, ctr(w, s[i])) - w->r[s[i]];
        best = c < best ? c : best;
    }
    return best;
}

/* Where hull facet f's power ray meets the hull: its cell's power vertex
 * projected on the facet's plane (the power edge's line is normal to it),
 * and the facet's width (the largest probe that leaves by it). */
static void opening_point(const walk *w, size_t f, double *x, double *rad)
{
    size_t c = w->fcell[2 * f], s[3];
    double nrm[3], t = 0;
    facet_spheres(w, c, w->fk[f], s);
    outward(w, c, w->fk[f], nrm);
    for (int d = 0; d < 3; d++)
        t += (w->pv[3 * c + d] - ctr(w, s[0])[d]) * nrm[d];
    for (int d = 0; d < 3; d++)
        x[d] = w->pv[3 * c + d] - t * nrm[d];
    *rad = w->fw[f];
}

/* The cocycle dual to tunnel facet f in the reduced basis: 1 on f, 0 on
 * the other tunnels and the tree, and summing to 0 on every ring (back
 * substitution: a column's other entries all come after its pivot). */
static void cocycle(const walk *w, const reduction *red, size_t f, unsigned char *phi)
{
    memset(phi, 0, w->nnt + 1);
    phi[w->nt[f]] = 1;
    for (size_t i = w->nnt; i > 0; i--) {
        size_t o = red->owner[i - 1];
        if (o == NONE)
            continue;
        unsigned char x = 0;
        for (size_t k = 1; k < red->kept[o].n; k++)
            x ^= phi[red->kept[o].v[k]];
        phi[i - 1] = x;
    }
}

/* The free facets at each node (CSR), for the searches. */
static int build_adjacency(walk *w)
{
    size_t nn = w->nc + 1;
    w->adj_start = mm_calloc_array(nn + 2, sizeof *w->adj_start);
    if (!w->adj_start)
        return MM_ENOMEM;
    for (size_t f = 0; f < w->nf; f++)
        if (w->ffree[f]) {
            w->adj_start[w->fcell[2 * f] + 2]++;
            w->adj_start[w->fcell[2 * f + 1] + 2]++;
        }
    for (size_t i = 0; i < nn; i++)
        w->adj_start[i + 2] += w->adj_start[i + 1];
    w->adj = mm_alloc_array(w->adj_start[nn + 1], sizeof *w->adj);
    if (!w->adj)
        return MM_ENOMEM;
    for (size_t f = 0; f < w->nf; f++)
        if (w->ffree[f])
            for (int e = 0; e < 2; e++)
                w->adj[w->adj_start[w->fcell[2 * f + e] + 1]++] = f;
    return MM_OK;
}

typedef struct heap_item {
    double d;
    size_t s;
} heap_item;

static void heap_push(heap_item *h, size_t *n, heap_item x)
{
    size_t i = (*n)++;
    while (i > 0 && (h[(i - 1) / 2].d > x.d
                     || (h[(i - 1) / 2].d == x.d && h[(i - 1) / 2].s > x.s))) {
        h[i] = h[(i - 1) / 2];
        i = (i - 1) / 2;
    }
    h[i] = x;
}

static heap_item heap_pop(heap_item *h, size_t *n)
{
    heap_item top = h[0], x = h[--(*n)];
    size_t i = 0;
    for (;;) {
        size_t c = 2 * i + 1;
        if (c >= *n)
            break;
        if (c + 1 < *n && (h[c + 1].d < h[c].d || (h[c + 1].d == h[c].d && h[c + 1].s < h[c].s)))
            c++;
        if (h[c].d > x.d || (h[c].d == x.d && h[c].s > x.s))
            break;
        h[i] = h[c];
        i = c;
    }
    h[i] = x;
    return top;
}

/* Length of the centreline step across free facet f from node x. */
static double step_len(const walk *w, size_t f, size_t x)
{
    size_t y = w->fcell[2 * f] == x ? w->fcell[2 * f + 1] : w->fcell[2 * f];
    double o[3], rad;
    if (x != w->nc && y != w->nc)
        return dist3(w->pv + 3 * x, w->pv + 3 * y);
    opening_point(w, f, o, &rad);
    return dist3(w->pv + 3 * (x == w->nc ? y : x), o);
}

static int sorted_unique(size_t *v, size_t n, size_t **out, size_t *nout)
{
    size_t m = 0;
    qsort(v, n, sizeof *v, cmp_size);
    for (size_t i = 0; i < n; i++)
        if (!m || v[i] != v[m - 1])
            v[m++] = v[i];
    *out = mm_realloc_array(v, m, sizeof *v);
    if (!*out)
        return free(v), MM_ENOMEM;
    *nout = m;
    return MM_OK;
}

/* Spheres of the channel's cells, and those touching the bottleneck. */
static int fill_spheres(const walk *w, mm_tunnel *t, const size_t *nodes, size_t n, double tol)
{
    size_t *lin = mm_alloc_array(n, 4 * sizeof *lin), *ring = NULL, nr = 0;
    if (!lin)
        return MM_ENOMEM;
    for (size_t i = 0; i < n; i++)
        memcpy(lin + 4 * i, w->v.cells + 4 * nodes[i], 4 * sizeof *lin);
    if (sorted_unique(lin, 4 * n, &t->lining, &t->n_lining))
        return MM_ENOMEM;
    ring = mm_alloc_array(w->v.n_spheres, sizeof *ring);
    if (!ring)
        return MM_ENOMEM;
    for (size_t s = 0; s < w->v.n_spheres; s++)
        if (w->v.status[s] != MM_ALPHA_HIDDEN
            && dist3(t->bottleneck_xyz, ctr(w, s)) - w->r[s] <= t->bottleneck + tol)
            ring[nr++] = s;
    return sorted_unique(ring, nr, &t->ring, &t->n_ring);
}

/* Centreline points and radii (openings and power vertices), length, and
 * the spheres of the channel's cells and those touching the bottleneck. */
static int fill_path(const walk *w, mm_tunnel *t, const size_t *nodes, size_t n, double tol)
{
    size_t np = n + (size_t)t->n_openings, k = 0;
    t->path_xyz = mm_alloc_array(np, 3 * sizeof *t->path_xyz);
    t->path_radius = mm_alloc_array(np, sizeof *t->path_radius);
    if (!t->path_xyz || !t->path_radius)
        return MM_ENOMEM;
    if (t->n_openings) {
        memcpy(t->path_xyz, t->opening_xyz[0], 3 * sizeof(double));
        t->path_radius[k++] = t->opening_radius[0];
    }
    for (size_t i = 0; i < n; i++, k++) {
        memcpy(t->path_xyz + 3 * k, w->pv + 3 * nodes[i], 3 * sizeof(double));
        t->path_radius[k] = clearance(w, w->pv + 3 * nodes[i], w->v.cells + 4 * nodes[i], 4);
    }
    if (t->n_openings) {
        memcpy(t->path_xyz + 3 * k, t->opening_xyz[1], 3 * sizeof(double));
        t->path_radius[k++] = t->opening_radius[1];
    }
    t->n_path = k;
    t->length = 0;
    for (size_t i = 1; i < k; i++)
        t->length += dist3(t->path_xyz + 3 * (i - 1), t->path_xyz + 3 * i);
    if (!t->n_openings && k > 1)
        t->length += dist3(t->path_xyz + 3 * (k - 1), t->path_xyz);
    return fill_spheres(w, t, nodes, n, tol);
}

/* Work arrays of the per-tunnel search, sized once. */
typedef struct scratch {
    unsigned char *phi, *bulk, *pot;
    size_t *prev, *nodes, *facets, *queue;
    double *dist;
    heap_item *heap;
} scratch;

static void scratch_free(scratch *sc)
{
    free(sc->phi);
    free(sc->bulk);
    free(sc->pot);
    free(sc->prev);
    free(sc->nodes);
    free(sc->facets);
    free(sc->queue);
    free(sc->dist);
    free(sc->heap);
}

static int scratch_alloc(const walk *w, scratch *sc)
{
    size_t nn = w->nc + 1, ns = 2 * nn;
    sc->phi = mm_alloc_array(w->nnt + 1, 1);
    sc->bulk = mm_alloc_array(nn, 1);
    sc->pot = mm_alloc_array(nn, 1);
    sc->prev = mm_alloc_array(ns, sizeof *sc->prev);
    sc->nodes = mm_alloc_array(ns, sizeof *sc->nodes);
    sc->facets = mm_alloc_array(ns, sizeof *sc->facets);
    sc->queue = mm_alloc_array(nn, sizeof *sc->queue);
    sc->dist = mm_alloc_array(ns, sizeof *sc->dist);
    sc->heap = mm_alloc_array(2 * w->adj_start[nn] + nn + 2, sizeof *sc->heap);
    return sc->phi && sc->bulk && sc->pot && sc->prev && sc->nodes && sc->facets && sc->queue
                   && sc->dist && sc->heap ? MM_OK : MM_ENOMEM;
}

static size_t other_end(const walk *w, size_t f, size_t x)
{
    return w->fcell[2 * f] == x ? w->fcell[2 * f + 1] : w->fcell[2 * f];
}

static unsigned char phi_of(const walk *w, const unsigned char *phi, size_t f)
{
    return w->nt[f] != NONE ? phi[w->nt[f]] : 0;
}

/* The bulk: the nodes a probe wider than wide reaches from the outside (or
 * just root for a component inside the hull), with the cocycle's potential
 * on it (phi sums to 0 on every loop there, since no loop wider than the
 * tunnel's bottleneck is in its class). */
static void mark_bulk(const walk *w, scratch *sc, size_t root, double wide)
{
    size_t head = 0, tail = 0;
    memset(sc->bulk, 0, w->nc + 1);
    sc->bulk[root] = 1;
    sc->pot[root] = 0;
    sc->queue[tail++] = root;
    while (root == w->nc && head < tail) {
        size_t x = sc->queue[head++];
        for (size_t j = w->adj_start[x]; j < w->adj_start[x + 1]; j++) {
            size_t f = w->adj[j], y = other_end(w, f, x);
            if (w->fw[f] <= wide || sc->bulk[y])
                continue;
            sc->bulk[y] = 1;
            sc->pot[y] = sc->pot[x] ^ phi_of(w, sc->phi, f);
            sc->queue[tail++] = y;
        }
    }
}

/* Shortest path from the bulk back to the bulk that the cocycle counts odd
 * (relative to its potential there), through facets at least b wide:
 * Dijkstra on the two-sheeted cover (node, parity) from every bulk node at
 * once.  prev[state] = the facet arrived by; returns the end state, or
 * NONE. */
static size_t odd_loop(const walk *w, scratch *sc, double b)
{
    size_t ns = 2 * (w->nc + 1), nh = 0, nsrc = 0, next = 0, *src = sc->queue;
    for (size_t i = 0; i < ns; i++) {
        sc->dist[i] = INFINITY;
        sc->prev[i] = NONE;
    }
    /* The sources (distance 0, ascending state) stay in their own list and
     * are merged with the heap by (distance, state), the heap's order, so
     * the pops come in exactly the order of one heap holding them all,
     * without a logarithmic pop for each of the many bulk nodes. */
    for (size_t x = 0; x <= w->nc; x++)
        if (sc->bulk[x]) {
            sc->dist[2 * x + sc->pot[x]] = 0;
            src[nsrc++] = 2 * x + sc->pot[x];
        }
    while (nh || next < nsrc) {
        heap_item it;
        if (next < nsrc && (!nh || sc->heap[0].d > 0 || sc->heap[0].s > src[next]))
            it = (heap_item){0, src[next++]};
        else
            it = heap_pop(sc->heap, &nh);
        size_t x = it.s / 2, par = it.s % 2;
        if (it.d > sc->dist[it.s])
            continue;
        if (sc->bulk[x] && par != sc->pot[x])
            return it.s;
        for (size_t j = w->adj_start[x]; j < w->adj_start[x + 1]; j++) {
            size_t f = w->adj[j], y = other_end(w, f, x);
            if (w->fw[f] < b || y == x)
                continue;
            size_t t = 2 * y + (par ^ phi_of(w, sc->phi, f));
            double d = it.d + step_len(w, f, x);
            if (d < sc->dist[t]) {
                sc->dist[t] = d;
                sc->prev[t] = f;
                heap_push(sc->heap, &nh, (heap_item){d, t});
            }
        }
    }
    return NONE;
}

/* The path's nodes from its bulk start to its bulk end, and its facets
 * (nodes[i] -> nodes[i + 1] by facets[i]); returns the node count. */
static size_t unwind(const walk *w, scratch *sc, size_t end)
{
    size_t n = 0, s = end;
    sc->nodes[n++] = s / 2;
    while (sc->prev[s] != NONE) {
        size_t f = sc->prev[s], y = other_end(w, f, s / 2);
        sc->facets[n - 1] = f;
        s = 2 * y + ((s % 2) ^ phi_of(w, sc->phi, f));
        sc->nodes[n++] = y;
    }
    for (size_t i = 0; i < n / 2; i++) {
        size_t t = sc->nodes[i];
        sc->nodes[i] = sc->nodes[n - 1 - i];
        sc->nodes[n - 1 - i] = t;
    }
    for (size_t i = 0; i < (n - 1) / 2; i++) {
        size_t t = sc->facets[i];
        sc->facets[i] = sc->facets[n - 2 - i];
        sc->facets[n - 2 - i] = t;
    }
    return n;
}

/* The tunnel of non-pivot facet f: the shortest channel, at least as wide
 * as f, from the bulk solvent back to it that the dual cocycle counts odd;
 * when no such channel reaches the bulk (or the component has no bulk),
 * the shortest such loop through f's cell, without openings. */
static int tunnel_from(const walk *w, const reduction *red, size_t f, const mm_tunnels_opts *o,
                       scratch *sc, mm_tunnel *t)
{
    size_t root = w->fcell[2 * f], n, nb = 0, end;
    while (w->parent[root] != NONE)
        root = w->parent[root];
    memset(t, 0, sizeof *t);
    cocycle(w, red, f, sc->phi);
    mark_bulk(w, sc, root, fmax(o->shell_radius, w->fw[f]));
    if ((end = odd_loop(w, sc, w->fw[f])) == NONE) {
        /* Behind a mouth narrower than the bottleneck (or in a closed
         * cavity whose tree root is narrower to reach): the loop through
         * f's own cell, which exists (f's fundamental cycle). */
        root = w->fcell[2 * f];
        mark_bulk(w, sc, root, 0);
        if ((end = odd_loop(w, sc, w->fw[f])) == NONE)
            return MM_EINTERNAL;
    }
    n = unwind(w, sc, end);
    for (size_t i = 1; i + 1 < n; i++)
        if (w->fw[sc->facets[i]] < w->fw[sc->facets[nb]])
            nb = i;
    t->bottleneck = facet_width(w, sc->facets[nb], t->bottleneck_xyz);
    if (root != w->nc)
        return fill_path(w, t, sc->nodes, n - 1, o->ring_tol);
    t->n_openings = 2;
    for (int k = 0; k < 2; k++) {
        size_t g = sc->facets[k ? n - 2 : 0];
        t->opening_radius[k] = facet_width(w, g, t->opening_xyz[k]);
    }
    return fill_path(w, t, sc->nodes + 1, n - 2, o->ring_tol);
}

/* ---- ranking and the public functions ---- */

static int cmp_tunnel(const void *x, const void *y)
{
    const mm_tunnel *a = x, *b = y;
    if (a->bottleneck != b->bottleneck)
        return a->bottleneck > b->bottleneck ? -1 : 1;
    if (a->length != b->length)
        return a->length < b->length ? -1 : 1;
    for (int d = 0; d < 3; d++)
        if (a->bottleneck_xyz[d] != b->bottleneck_xyz[d])
            return a->bottleneck_xyz[d] < b->bottleneck_xyz[d] ? -1 : 1;
    return 0;
}

static void tunnel_clear(mm_tunnel *t)
{
    free(t->path_xyz);
    free(t->path_radius);
    free(t->lining);
    free(t->ring);
}

void mm_tunnels_free(mm_tunnels *t)
{
    if (!t)
        return;
    for (size_t i = 0; i < t->n; i++)
        tunnel_clear(&t->t[i]);
    free(t->t);
    free(t);
}

/* The tunnels of the built complex into res. */
static int collect(const walk *w, const mm_tunnels_opts *o, mm_tunnels *res)
{
    reduction red = {NULL, 0, mm_alloc_array(w->nnt, sizeof(size_t))};
    scratch sc = {0};
    size_t m = 0;
    int rc = red.owner ? reduce_rings(w, &red) : MM_ENOMEM;
    for (size_t i = 0; !rc && i < w->nnt; i++)
        m += red.owner[i] == NONE;
    if (!rc && !(res->t = mm_calloc_array(m, sizeof *res->t)))
        rc = MM_ENOMEM;
    if (!rc && m)
        rc = scratch_alloc(w, &sc);
    for (size_t i = w->nnt; !rc && i > 0; i--)
        if (red.owner[i - 1] == NONE) {
            rc = tunnel_from(w, &red, w->nt_facet[i - 1], o, &sc, &res->t[res->n]);
            res->n++;
        }
    scratch_free(&sc);
    reduction_free(&red);
    if (!rc)
        qsort(res->t, res->n, sizeof *res->t, cmp_tunnel);
    return rc;
}

/* The tunnels of alpha shape a (full mode) whose β1 is topo's, with atom
 * radii r, into res. */
static int find_on(const mm_alpha *a, const mm_topology *topo, const double *r,
                   const mm_tunnels_opts *o, mm_tunnels *res, mm_err *err)
{
    walk w;
    int rc = MM_OK;
    res->beta1 = topo->beta1;
    memset(&w, 0, sizeof w);
    mm_alpha_get_view(a, &w.v);
    if (w.v.dim == 3) {
        rc = walk_build(&w, a, r);
        if (!rc)
            rc = collect(&w, o, res);
        walk_free(&w);
        if (rc)
            mm_err_set(err, rc, rc == MM_ENOMEM ? "tunnels: out of memory"
                                                : "tunnels: no loop found for a tunnel");
    }
    return rc;
}

static int find_in(size_t n, const double *xyz, const double *r, const double *rin,
                   const mm_tunnels_opts *o, mm_tunnels *res, mm_err *err)
{
    mm_alpha *a = NULL;
    mm_topology *topo = NULL;
    int rc = mm_alpha_create(n, xyz, rin, &a, err);
    if (!rc)
        rc = mm_topology_compute(a, &topo, err);
    if (!rc)
        rc = find_on(a, topo, r, o, res, err);
    mm_topology_free(topo);
    mm_alpha_free(a);
    return rc;
}

int mm_tunnels_find(size_t n, const double *xyz, const double *r,
                    const mm_tunnels_opts *o, mm_tunnels **out, mm_err *err)
{
    mm_tunnels_opts def;
    if (!o) {
        mm_tunnels_opts_default(&def);
        o = &def;
    }
    if (!(o->probe >= 0) || !isfinite(o->probe) || !(o->ring_tol >= 0)
        || !(o->shell_radius >= 0))
        return mm_err_set(err, MM_EINVAL, "tunnels: probe and ring tolerance must be >= 0");
    mm_tunnels *res = calloc(1, sizeof *res);
    double *rin = mm_alloc_array(n, sizeof *rin);
    int rc = MM_OK;
    if (!res || !rin) {
        rc = mm_err_set(err, MM_ENOMEM, "tunnels: out of memory");
        goto fail;
    }
    for (size_t i = 0; i < n; i++)
        rin[i] = r[i] + o->probe;
    res->probe = o->probe;
    rc = find_in(n, xyz, r, rin, o, res, err);
    if (rc)
        goto fail;
    free(rin);
    *out = res;
    return MM_OK;
fail:
    free(rin);
    mm_tunnels_free(res);
    return rc;
}

/* The atom radii of inflated spheres s (below the probe: 0), as
 * mm_tunnels_find_inflated takes them; *same tells whether adding the
 * probe back gives s's radii bit for bit (then s's own triangulation is the
 * one mm_tunnels_find would build). */
static double *deflate(const mm_spheres *s, double probe, int *same)
{
    double *r = mm_alloc_array(s->n, sizeof *r);
    *same = r != NULL;
    for (size_t i = 0; r && i < s->n; i++) {
        r[i] = s->r[i] > probe ? s->r[i] - probe : 0;
        *same &= r[i] + probe == s->r[i];
    }
    return r;
}

int mm_tunnels_find_inflated(const mm_spheres *s, const mm_tunnels_opts *o, mm_tunnels **out,
                             mm_err *err)
{
    mm_tunnels_opts def;
    if (!o) {
        mm_tunnels_opts_default(&def);
        o = &def;
    }
    int same;
    double *r = deflate(s, o->probe, &same);
    if (!r)
        return mm_err_set(err, MM_ENOMEM, "tunnels: out of memory");
    int rc = mm_tunnels_find(s->n, s->xyz, r, o, out, err);
    free(r);
    return rc;
}

int mm_tunnels_find_alpha(const mm_spheres *s, const mm_alpha *a, const mm_topology *topo,
                          const mm_tunnels_opts *o, mm_tunnels **out, mm_err *err)
{
    mm_tunnels_opts def;
    mm_alpha_view v;
    int same;
    if (!o) {
        mm_tunnels_opts_default(&def);
        o = &def;
    }
    mm_alpha_get_view(a, &v);
    if (v.n_spheres != s->n || (s->n && (v.xyz != s->xyz || v.r != s->r))
        || (v.dim == 3 && !v.tri_edges))
        return mm_err_set(err, MM_EINVAL, "tunnels: the alpha shape is not the full one of "
                                          "these spheres");
    if (!(o->probe >= 0) || !isfinite(o->probe) || !(o->ring_tol >= 0)
        || !(o->shell_radius >= 0))
        return mm_err_set(err, MM_EINVAL, "tunnels: probe and ring tolerance must be >= 0");
    double *r = deflate(s, o->probe, &same);
    mm_tunnels *res = r ? calloc(1, sizeof *res) : NULL;
    int rc = MM_OK;
    if (!res) {
        free(r);
        return mm_err_set(err, MM_ENOMEM, "tunnels: out of memory");
    }
    if (!same) {
        /* Radii that do not round-trip: the triangulation of r + probe is
         * not a's, build it as mm_tunnels_find_inflated does. */
        mm_tunnels_free(res);
        rc = mm_tunnels_find(s->n, s->xyz, r, o, out, err);
        free(r);
        return rc;
    }
    res->probe = o->probe;
    rc = find_on(a, topo, r, o, res, err);
    free(r);
    if (rc) {
        mm_tunnels_free(res);
        return rc;
    }
    *out = res;
    return MM_OK;
}
