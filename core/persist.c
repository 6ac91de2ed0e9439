/* core/persist.c — filtration values of the weighted alpha complex and its
 * persistence pairs (see core/persist.h; algorithms in HACKING.md). */
#include "core/persist.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

/* Ill-conditioned orthogonal spheres are computed in long double (ortho). */
typedef long double ld;

/* Working state of one computation. */
typedef struct build {
    mm_alpha_view v;
    mm_persist *p;
    size_t *vid;          /* n_spheres: vertex id of a sphere, or NONE */
    size_t *tri_edge;     /* 3 * n_triangles edge indices */
    double *centre;       /* 3 per simplex below cells: orthocentre */
    double *rho;          /* own squared orthoradius per simplex */
    unsigned char *attached;
    double *comin;        /* lowest coface value */
} build;

/* The smallest sphere orthogonal to k+1 weighted points (sphere indices s):
 * centre c in their affine hull, returns its squared radius.  Defined for
 * double (ortho_d, the fast path) and long double (ortho_ld, redone for flat
 * or large simplices) from one body, so the two cannot drift apart. */
#define MM_ORTHO_DEFINE(NAME, T, ABS)                                             \
    static T NAME(const mm_alpha_view *v, const size_t *s, int k, T c[3])         \
    {                                                                             \
        const double *p0 = v->xyz + 3 * s[0];                                     \
        T w0 = (T)v->r[s[0]] * v->r[s[0]];                                        \
        T d[3][3], g[3][4], lam[3] = {0, 0, 0};                                   \
        for (int j = 0; j < k; j++) {                                             \
            const double *pj = v->xyz + 3 * s[j + 1];                             \
            T wj = (T)v->r[s[j + 1]] * v->r[s[j + 1]], n2 = 0;                    \
            for (int a = 0; a < 3; a++) {                                         \
                d[j][a] = (T)pj[a] - p0[a];                                       \
                n2 += d[j][a] * d[j][a];                                          \
            }                                                                     \
            g[j][3] = (n2 - wj + w0) / 2;                                         \
        }                                                                         \
        for (int i = 0; i < k; i++)                                               \
            for (int j = 0; j < k; j++)                                           \
                g[i][j] = d[i][0] * d[j][0] + d[i][1] * d[j][1] + d[i][2] * d[j][2]; \
        /* Gaussian elimination with partial pivoting on the Gram system. */      \
        for (int i = 0; i < k; i++) {                                             \
            int piv = i;                                                          \
            for (int j = i + 1; j < k; j++)                                       \
                if (ABS(g[j][i]) > ABS(g[piv][i]))                                \
                    piv = j;                                                      \
            for (int a = 0; a < 4; a++) {                                         \
                T t = g[i][a];                                                    \
                g[i][a] = g[piv][a];                                              \
                g[piv][a] = t;                                                    \
            }                                                                     \
            for (int j = i + 1; j < k; j++) {                                     \
                T f = g[j][i] / g[i][i];                                          \
                for (int a = i; a < 4; a++)                                       \
                    g[j][a] -= f * g[i][a];                                       \
            }                                                                     \
        }                                                                         \
        for (int i = k - 1; i >= 0; i--) {                                        \
            T s2 = g[i][3];                                                       \
            for (int j = i + 1; j < k; j++)                                       \
                s2 -= g[i][j] * lam[j];                                           \
            lam[i] = s2 / g[i][i];                                                \
        }                                                                         \
        T u2 = 0;                                                                 \
        for (int a = 0; a < 3; a++) {                                             \
            T u = 0;                                                              \
            for (int j = 0; j < k; j++)                                           \
                u += lam[j] * d[j][a];                                            \
            c[a] = p0[a] + u;                                                     \
            u2 += u * u;                                                          \
        }                                                                         \
        return u2 - w0;                                                           \
    }

MM_ORTHO_DEFINE(ortho_ld, ld, fabsl)
MM_ORTHO_DEFINE(ortho_d, double, fabs)
#undef MM_ORTHO_DEFINE

/* det G / Π G_jj of the Gram matrix of the edges from s[0] (Hadamard's
 * ratio, 1 for orthogonal edges, near 0 for a flat simplex). */
static double flatness(const mm_alpha_view *v, const size_t *s, int k)
{
    double d[3][3], g[3][3];
    for (int j = 0; j < k; j++)
        for (int a = 0; a < 3; a++)
            d[j][a] = v->xyz[3 * s[j + 1] + a] - v->xyz[3 * s[0] + a];
    for (int i = 0; i < k; i++)
        for (int j = 0; j < k; j++)
            g[i][j] = d[i][0] * d[j][0] + d[i][1] * d[j][1] + d[i][2] * d[j][2];
    if (k == 1)
        return 1;
    double det = k == 2 ? g[0][0] * g[1][1] - g[0][1] * g[1][0]
                        : g[0][0] * (g[1][1] * g[2][2] - g[1][2] * g[2][1])
                              - g[0][1] * (g[1][0] * g[2][2] - g[1][2] * g[2][0])
                              + g[0][2] * (g[1][0] * g[2][1] - g[1][1] * g[2][0]);
    double diag = g[0][0] * g[1][1] * (k == 3 ? g[2][2] : 1);
    return diag > 0 ? det / diag : 0;
}

/* The orthogonal sphere in double, redone in long double for a flat
 * simplex (Hadamard ratio below 1e-3) or a large sphere (|ρ| > 1e3 Å²),
 * whose Gram systems are ill conditioned: in double alone a sliver of
 * 1ATP was 8e-9 off GUDHI's exact value and a flat hull cell of 3tki 2e-7
 * (relative). */
static double ortho(const mm_alpha_view *v, const size_t *s, int k, double c[3])
{
    double r = ortho_d(v, s, k, c);
    if (fabs(r) > 1e3 || flatness(v, s, k) < 1e-3) {
        ld cl[3];
        r = (double)ortho_ld(v, s, k, cl);
        for (int a = 0; a < 3; a++)
            c[a] = (double)cl[a];
    }
    return r;
}

/* 1 if sphere q lies strictly inside the orthogonal sphere (c, rho): its
 * power distance to it is negative (GUDHI's "not Gabriel"). */
static int inside(const mm_alpha_view *v, size_t q, const double c[3], double rho)
{
    const double *x = v->xyz + 3 * q;
    double d2 = 0;
    for (int a = 0; a < 3; a++)
        d2 += (x[a] - c[a]) * (x[a] - c[a]);
    return d2 - v->r[q] * v->r[q] < rho;
}

/* Edge index of spheres (a, b), a < b, in the sorted tri_edges, or NONE:
 * a short scan of a's edges, which start at first[a] (first: n_spheres + 1
 * offsets, from edge_starts). */
static size_t find_edge(const mm_alpha_view *v, const size_t *first, size_t a, size_t b)
{
    for (size_t i = first[a]; i < first[a + 1]; i++)
        if (v->tri_edges[2 * i + 1] == b)
            return i;
    return MM_PERSIST_NONE;
}

/* Where each sphere's edges (as the lower sphere) start in tri_edges;
 * caller frees. */
static size_t *edge_starts(const mm_alpha_view *v)
{
    size_t *first = mm_calloc_array(v->n_spheres + 2, sizeof *first);
    for (size_t i = 0; first && i < v->n_tri_edges; i++)
        first[v->tri_edges[2 * i] + 1]++;
    for (size_t i = 0; first && i < v->n_spheres; i++)
        first[i + 1] += first[i];
    return first;
}

/* The triangles: one per facet of a cell whose neighbour is the outside or
 * a later cell. */
static int make_triangles(build *b, mm_err *err)
{
    const mm_alpha_view *v = &b->v;
    mm_persist *p = b->p;
    size_t nt = 0;
    for (size_t c = 0; c < v->n_cells; c++)
        for (int k = 0; k < 4; k++) {
            size_t n = v->cell_neighbors[4 * c + k];
            nt += n == MM_ALPHA_INFINITE || n > c;
        }
    p->tri = mm_calloc_array(3 * nt + 1, sizeof *p->tri);
    p->tri_cells = mm_calloc_array(2 * nt + 1, sizeof *p->tri_cells);
    p->facet_tri = mm_calloc_array(4 * v->n_cells + 1, sizeof *p->facet_tri);
    b->tri_edge = mm_calloc_array(3 * nt + 1, sizeof *b->tri_edge);
    size_t *first = edge_starts(v);
    if (!p->tri || !p->tri_cells || !p->facet_tri || !b->tri_edge || !first) {
        free(first);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    p->n_triangles = nt;
    nt = 0;
    for (size_t c = 0; c < v->n_cells; c++)
        for (int k = 0; k < 4; k++) {
            size_t n = v->cell_neighbors[4 * c + k];
            if (n != MM_ALPHA_INFINITE && n < c)
                continue;
            size_t *t = p->tri + 3 * nt;
            for (int j = 0, m = 0; j < 4; j++)
                if (j != k)
                    t[m++] = v->cells[4 * c + j];
            p->tri_cells[2 * nt] = c;
            p->tri_cells[2 * nt + 1] = n;
            p->facet_tri[4 * c + k] = nt;
            if (n != MM_ALPHA_INFINITE)
                for (int j = 0; j < 4; j++)
                    if (v->cell_neighbors[4 * n + j] == c)
                        p->facet_tri[4 * n + j] = nt;
            size_t e[3] = {find_edge(v, first, t[0], t[1]), find_edge(v, first, t[0], t[2]),
                           find_edge(v, first, t[1], t[2])};
            for (int j = 0; j < 3; j++) {
                if (e[j] == MM_PERSIST_NONE) {
                    free(first);
                    return mm_err_set(err, MM_EINTERNAL, "a triangle's edge is not in the triangulation");
                }
                b->tri_edge[3 * nt + j] = e[j];
            }
            nt++;
        }
    free(first);
    return MM_OK;
}

/* Records that simplex lo (a face) has coface value val whose extra sphere
 * is q. */
static void coface(build *b, size_t lo, size_t q, double val)
{
    if (!b->attached[lo] && inside(&b->v, q, b->centre + 3 * lo, b->rho[lo]))
        b->attached[lo] = 1;
    if (val < b->comin[lo])
        b->comin[lo] = val;
}

static void settle(build *b, size_t lo, size_t hi)
{
    for (size_t i = lo; i < hi; i++)
        b->p->value[i] = b->attached[i] ? b->comin[i] : (double)b->rho[i];
}

/* Filtration values, from the cells down to the vertices. */
static void values(build *b)
{
    const mm_alpha_view *v = &b->v;
    mm_persist *p = b->p;
    size_t e0 = p->n_vertices, t0 = e0 + p->n_edges, c0 = t0 + p->n_triangles;
    double c[3];
    for (size_t i = 0; i < p->n_vertices; i++) {
        b->rho[i] = -v->r[p->vert[i]] * v->r[p->vert[i]];
        for (int a = 0; a < 3; a++)
            b->centre[3 * i + a] = v->xyz[3 * p->vert[i] + a];
    }
    for (size_t i = 0; i < p->n_edges; i++)
        b->rho[e0 + i] = ortho(v, v->tri_edges + 2 * i, 1, b->centre + 3 * (e0 + i));
    for (size_t i = 0; i < p->n_triangles; i++)
        b->rho[t0 + i] = ortho(v, p->tri + 3 * i, 2, b->centre + 3 * (t0 + i));
    for (size_t i = 0; i < p->n_cells; i++)
        p->value[c0 + i] = ortho(v, v->cells + 4 * i, 3, c);
    for (size_t i = 0; i < c0; i++)
        b->comin[i] = INFINITY;
    for (size_t i = 0; i < p->n_cells; i++)
        for (int k = 0; k < 4; k++)
            coface(b, t0 + p->facet_tri[4 * i + k], v->cells[4 * i + k], p->value[c0 + i]);
    settle(b, t0, c0);
    for (size_t i = 0; i < p->n_triangles; i++) {
        const size_t *t = p->tri + 3 * i;
        static const int opp[3] = {2, 1, 0};
        for (int j = 0; j < 3; j++)
            coface(b, e0 + b->tri_edge[3 * i + j], t[opp[j]], p->value[t0 + i]);
    }
    settle(b, e0, t0);
    for (size_t i = 0; i < p->n_edges; i++) {
        const size_t *e = v->tri_edges + 2 * i;
        coface(b, b->vid[e[0]], e[1], p->value[e0 + i]);
        coface(b, b->vid[e[1]], e[0], p->value[e0 + i]);
    }
    settle(b, 0, e0);
}

static int dim_of(const mm_persist *p, size_t id)
{
    if (id < p->n_vertices)
        return 0;
    id -= p->n_vertices;
    if (id < p->n_edges)
        return 1;
    id -= p->n_edges;
    return id < p->n_triangles ? 2 : 3;
}

/* A double as an unsigned key with the same order (no NaN here). */
static uint64_t order_key(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    return u >> 63 ? ~u : u | (UINT64_C(1) << 63);
}

/* rank[] and its inverse order[] (caller frees *order): the simplices by
 * value, ties by id — ids grow with the dimension, so faces come before
 * their cofaces.  A stable least-significant-digit radix sort, 8 passes of
 * one byte, since this is the largest sort of the run. */
static int make_order(mm_persist *p, size_t **order, mm_err *err)
{
    size_t n = p->n_simplices;
    uint64_t *k = mm_alloc_array(n + 1, sizeof *k);
    size_t *a = mm_alloc_array(n + 1, sizeof *a), *b = mm_alloc_array(n + 1, sizeof *b);
    if (!k || !a || !b) {
        free(k);
        free(a);
        free(b);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    for (size_t i = 0; i < n; i++) {
        k[i] = order_key(p->value[i]);
        a[i] = i;
    }
    for (int pass = 0; pass < 8; pass++) {
        size_t count[257] = {0};
        int sh = 8 * pass;
        for (size_t i = 0; i < n; i++)
            count[((k[a[i]] >> sh) & 0xff) + 1]++;
        for (int d = 0; d < 256; d++)
            count[d + 1] += count[d];
        for (size_t i = 0; i < n; i++)
            b[count[(k[a[i]] >> sh) & 0xff]++] = a[i];
        size_t *t = a;
        a = b;
        b = t;
    }
    for (size_t i = 0; i < n; i++)
        p->rank[a[i]] = i;
    free(k);
    free(b);
    *order = a;
    return MM_OK;
}

static size_t uf_find(size_t *parent, size_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

static int add_pair(mm_persist *p, size_t *cap, int dim, size_t bs, size_t ds)
{
    if (p->value[ds] <= p->value[bs])
        return MM_OK;
    if (p->n_pairs == *cap) {
        size_t nc = *cap ? 2 * *cap : 256;
        mm_persist_pair *q = mm_realloc_array(p->pairs, nc, sizeof *q);
        if (!q)
            return MM_ENOMEM;
        p->pairs = q;
        *cap = nc;
    }
    p->pairs[p->n_pairs++] = (mm_persist_pair){dim, p->value[bs], p->value[ds], bs, ds};
    return MM_OK;
}

/* Dimension 0: union-find over the edges in filtration order; a root is
 * the oldest vertex of its component (elder rule). */
static int pairs0(mm_persist *p, const mm_alpha_view *v, const size_t *vid, const size_t *order,
                  size_t *cap)
{
    size_t *parent = mm_calloc_array(p->n_vertices + 1, sizeof *parent);
    if (!parent)
        return MM_ENOMEM;
    for (size_t i = 0; i < p->n_vertices; i++)
        parent[i] = i;
    int rc = MM_OK;
    for (size_t i = 0; i < p->n_simplices && !rc; i++) {
        size_t id = order[i];
        if (id < p->n_vertices || id >= p->n_vertices + p->n_edges)
            continue;
        const size_t *e = v->tri_edges + 2 * (id - p->n_vertices);
        size_t a = uf_find(parent, vid[e[0]]), b = uf_find(parent, vid[e[1]]);
        if (a == b)
            continue;
        size_t young = p->rank[a] > p->rank[b] ? a : b, old = a + b - young;
        parent[young] = old;
        rc = add_pair(p, cap, 0, young, id);
    }
    for (size_t i = 0; i < p->n_vertices; i++)
        p->n_essential[0] += parent[i] == i;
    free(parent);
    return rc;
}

/* Dimension 2 by duality: the complement's cells and the outside (node
 * n_cells) joined across triangles in decreasing order; a root is the
 * latest cell of its piece (the outside is older than any).  A triangle
 * joining two pieces creates a 2-cycle that the younger piece's root
 * kills; one inside a piece kills a 1-cycle (*negative). */
static int pairs2(mm_persist *p, const size_t *order, unsigned char *negative, size_t *cap)
{
    size_t nc = p->n_cells, t0 = p->n_vertices + p->n_edges;
    size_t *parent = mm_calloc_array(nc + 1, sizeof *parent);
    if (!parent)
        return MM_ENOMEM;
    for (size_t i = 0; i <= nc; i++)
        parent[i] = i;
    int rc = MM_OK;
    for (size_t i = p->n_simplices; i-- > 0 && !rc;) {
        size_t id = order[i];
        if (id < t0 || id >= t0 + p->n_triangles)
            continue;
        size_t t = id - t0, ca = p->tri_cells[2 * t], cb = p->tri_cells[2 * t + 1];
        size_t a = uf_find(parent, ca == MM_ALPHA_INFINITE ? nc : ca);
        size_t b = uf_find(parent, cb == MM_ALPHA_INFINITE ? nc : cb);
        if (a == b) {
            negative[t] = 1;
            continue;
        }
        size_t young;
        if (a == nc || b == nc)
            young = a == nc ? b : a;
        else
            young = p->rank[t0 + p->n_triangles + a] < p->rank[t0 + p->n_triangles + b] ? a : b;
        parent[young] = a + b - young;
        rc = add_pair(p, cap, 2, id, t0 + p->n_triangles + young);
    }
    free(parent);
    return rc;
}

/* a ^= b over Z2, both sorted descending; returns the new length or
 * (size_t)-1 when out of memory. */
static size_t xor_cols(size_t **a, size_t na, const size_t *b, size_t nb)
{
    size_t *r = mm_alloc_array(na + nb + 1, sizeof *r), i = 0, j = 0, n = 0;
    if (!r)
        return (size_t)-1;
    while (i < na || j < nb) {
        if (j == nb || (i < na && (*a)[i] > b[j]))
            r[n++] = (*a)[i++];
        else if (i == na || b[j] > (*a)[i])
            r[n++] = b[j++];
        else
            i++, j++;
    }
    free(*a);
    *a = r;
    return n;
}

/* c[0] >= c[1] >= c[2] (three compare-exchanges: a qsort call per
 * triangle cost more than the reduction). */
static void sort3_desc(size_t *c)
{
    size_t t;
    if (c[0] < c[1])
        t = c[0], c[0] = c[1], c[1] = t;
    if (c[1] < c[2])
        t = c[1], c[1] = c[2], c[2] = t;
    if (c[0] < c[1])
        t = c[0], c[0] = c[1], c[1] = t;
}

/* Dimension 1: the standard column reduction of the triangles that kill a
 * 1-cycle (the others reduce to zero, known from pairs2). */
static int pairs1(mm_persist *p, const size_t *tri_edge, const size_t *order,
                  const unsigned char *negative, size_t *cap)
{
    size_t t0 = p->n_vertices + p->n_edges, n = p->n_simplices;
    size_t **col = mm_calloc_array(n + 1, sizeof *col), *len = mm_calloc_array(n + 1, sizeof *len);
    size_t *owner = mm_alloc_array(n + 1, sizeof *owner);
    int rc = col && len && owner ? MM_OK : MM_ENOMEM;
    for (size_t i = 0; i < n && !rc; i++)
        owner[i] = MM_PERSIST_NONE;
    for (size_t i = 0; i < n && !rc; i++) {
        size_t id = order[i];
        if (id < t0 || id >= t0 + p->n_triangles || !negative[id - t0])
            continue;
        size_t *c = mm_alloc_array(3, sizeof *c), m = 3;
        if (!c) {
            rc = MM_ENOMEM;
            break;
        }
        for (int j = 0; j < 3; j++)
            c[j] = p->rank[p->n_vertices + tri_edge[3 * (id - t0) + j]];
        sort3_desc(c);
        while (m && owner[c[0]] != MM_PERSIST_NONE && m != (size_t)-1)
            m = xor_cols(&c, m, col[owner[c[0]]], len[owner[c[0]]]);
        if (m == (size_t)-1 || m == 0) {
            free(c);
            rc = m ? MM_ENOMEM : MM_EINTERNAL;
            break;
        }
        col[i] = c;
        len[i] = m;
        owner[c[0]] = i;
        rc = add_pair(p, cap, 1, order[c[0]], id);
    }
    for (size_t i = 0; col && i < n; i++)
        free(col[i]);
    free(col);
    free(len);
    free(owner);
    return rc;
}

static int cmp_pair(const void *x, const void *y)
{
    const mm_persist_pair *a = x, *b = y;
    if (a->dim != b->dim)
        return a->dim < b->dim ? -1 : 1;
    if (a->birth != b->birth)
        return a->birth < b->birth ? -1 : 1;
    if (a->death != b->death)
        return a->death < b->death ? -1 : 1;
    if (a->birth_simplex != b->birth_simplex)
        return a->birth_simplex < b->birth_simplex ? -1 : 1;
    return a->death_simplex < b->death_simplex ? -1 : a->death_simplex > b->death_simplex;
}

/* Allocates p's arrays and the working state for the simplices of b->v. */
static int setup(build *b, mm_err *err)
{
    const mm_alpha_view *v = &b->v;
    mm_persist *p = b->p;
    b->vid = mm_alloc_array(v->n_spheres + 1, sizeof *b->vid);
    p->vert = mm_alloc_array(v->n_spheres + 1, sizeof *p->vert);
    if (!b->vid || !p->vert)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < v->n_spheres; i++) {
        b->vid[i] = MM_PERSIST_NONE;
        if (v->status[i] != MM_ALPHA_HIDDEN) {
            b->vid[i] = p->n_vertices;
            p->vert[p->n_vertices++] = i;
        }
    }
    p->n_edges = v->dim == 3 ? v->n_tri_edges : 0;
    p->n_cells = v->dim == 3 ? v->n_cells : 0;
    if (v->dim == 3) {
        int rc = make_triangles(b, err);
        if (rc)
            return rc;
    }
    p->n_simplices = p->n_vertices + p->n_edges + p->n_triangles + p->n_cells;
    size_t below = p->n_simplices - p->n_cells + 1;
    p->value = mm_calloc_array(p->n_simplices + 1, sizeof *p->value);
    p->rank = mm_calloc_array(p->n_simplices + 1, sizeof *p->rank);
    p->cell_pair = mm_alloc_array(p->n_cells + 1, sizeof *p->cell_pair);
    b->centre = mm_calloc_array(3 * below, sizeof *b->centre);
    b->rho = mm_calloc_array(below, sizeof *b->rho);
    b->attached = mm_calloc_array(below, 1);
    b->comin = mm_calloc_array(below, sizeof *b->comin);
    if (!p->value || !p->rank || !p->cell_pair || !b->centre || !b->rho || !b->attached
        || !b->comin)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < p->n_cells; i++)
        p->cell_pair[i] = MM_PERSIST_NONE;
    return MM_OK;
}

int mm_persist_compute(const mm_alpha *a, mm_persist **out, mm_err *err)
{
    build b;
    memset(&b, 0, sizeof b);
    mm_alpha_get_view(a, &b.v);
    if (b.v.dim == 3 && (!b.v.tri_edges || !b.v.cells))
        return mm_err_set(err, MM_EINVAL, "persistence needs a full (not lean) alpha-shape");
    size_t *order = NULL, cap = 0;
    unsigned char *negative = NULL;
    b.p = calloc(1, sizeof *b.p);
    int rc = b.p ? setup(&b, err) : mm_err_set(err, MM_ENOMEM, "out of memory");
    if (rc)
        goto fail;
    values(&b);
    negative = mm_calloc_array(b.p->n_triangles + 1, 1);
    if (!negative)
        rc = MM_ENOMEM;
    if (!rc && (rc = make_order(b.p, &order, err)))
        goto fail;
    if (!rc)
        rc = pairs0(b.p, &b.v, b.vid, order, &cap);
    if (!rc)
        rc = pairs2(b.p, order, negative, &cap);
    if (!rc)
        rc = pairs1(b.p, b.tri_edge, order, negative, &cap);
    if (rc) {
        rc = rc == MM_ENOMEM ? mm_err_set(err, rc, "out of memory")
                             : mm_err_set(err, rc, "persistence: a triangle reduced to zero");
        goto fail;
    }
    qsort(b.p->pairs, b.p->n_pairs, sizeof *b.p->pairs, cmp_pair);
    for (size_t i = 0; i < b.p->n_cells; i++)
        b.p->cell_pair[i] = MM_PERSIST_NONE;
    for (size_t i = 0; i < b.p->n_pairs; i++)
        if (b.p->pairs[i].dim == 2)
            b.p->cell_pair[b.p->pairs[i].death_simplex - (b.p->n_simplices - b.p->n_cells)] = i;
    *out = b.p;
    b.p = NULL;
fail:
    mm_persist_free(b.p);
    free(order);
    free(negative);
    free(b.vid);
    free(b.tri_edge);
    free(b.centre);
    free(b.rho);
    free(b.attached);
    free(b.comin);
    return rc;
}

int mm_persist_simplex(const mm_persist *p, const mm_alpha *a, size_t id, size_t v[4])
{
    mm_alpha_view av;
    mm_alpha_get_view(a, &av);
    if (id >= p->n_simplices)
        return -1;
    int d = dim_of(p, id);
    size_t base = d == 0 ? 0 : d == 1 ? p->n_vertices : d == 2 ? p->n_vertices + p->n_edges
                                                                  : p->n_simplices - p->n_cells;
    size_t k = id - base;
    for (int j = 0; j <= d; j++)
        v[j] = d == 0 ? p->vert[k] : d == 1 ? av.tri_edges[2 * k + j]
               : d == 2 ? p->tri[3 * k + j] : av.cells[4 * k + j];
    return d;
}

void mm_persist_probe(const mm_persist *p, const mm_alpha *a, size_t id, double alpha,
                      double probe, double *mean, double *spread)
{
    mm_alpha_view av;
    size_t s[4];
    mm_alpha_get_view(a, &av);
    int d = mm_persist_simplex(p, a, id, s);
    double sum = 0, lo = INFINITY, hi = -INFINITY;
    for (int j = 0; j <= d; j++) {
        double R = av.r[s[j]], g = R * R + alpha;
        double q = (g > 0 ? sqrt(g) : 0) - (R - probe);
        sum += q;
        lo = q < lo ? q : lo;
        hi = q > hi ? q : hi;
    }
    *mean = d >= 0 ? sum / (d + 1) : NAN;
    *spread = d >= 0 ? hi - lo : NAN;
}

void mm_persist_free(mm_persist *p)
{
    if (!p)
        return;
    free(p->value);
    free(p->rank);
    free(p->vert);
    free(p->tri);
    free(p->tri_cells);
    free(p->facet_tri);
    free(p->pairs);
    free(p->cell_pair);
    free(p);
}
