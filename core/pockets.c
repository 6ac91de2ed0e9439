/* core/pockets.c — pockets from the dimension-2 persistence (see
 * core/pockets.h; the rule in HACKING.md, "Persistence and pockets"). */
#include "core/pockets.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/ballvol.h"

void mm_pocket_opts_default(mm_pocket_opts *o)
{
    o->probe = 1.4;
    o->min_persistence = 0.2;
}

/* Union-find over the empty cells and the outside (node nc) that keeps
 * each piece's members as a linked list, and its latest cell (the root). */
typedef struct pieces {
    size_t nc;
    size_t *parent, *next, *tail, *size;
} pieces;

/* A piece recorded when its mouth closed: a pocket candidate. */
typedef struct cand {
    size_t pair, root, n;
    size_t *cells;
} cand;

typedef struct work {
    const mm_persist *p;
    mm_alpha_view v;
    const mm_pocket_opts *o;
    pieces u;
    cand *c;
    size_t n_cand, cap;
    size_t *label;           /* per cell: the innermost candidate holding
                                it, or MM_PERSIST_NONE */
} work;

static size_t find(size_t *parent, size_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

static int pieces_init(pieces *u, size_t nc)
{
    u->nc = nc;
    u->parent = mm_alloc_array(nc + 1, sizeof *u->parent);
    u->next = mm_alloc_array(nc + 1, sizeof *u->next);
    u->tail = mm_alloc_array(nc + 1, sizeof *u->tail);
    u->size = mm_alloc_array(nc + 1, sizeof *u->size);
    if (!u->parent || !u->next || !u->tail || !u->size)
        return MM_ENOMEM;
    for (size_t i = 0; i <= nc; i++) {
        u->parent[i] = u->tail[i] = i;
        u->next[i] = MM_PERSIST_NONE;
        u->size[i] = 1;
    }
    return MM_OK;
}

static void pieces_free(pieces *u)
{
    free(u->parent);
    free(u->next);
    free(u->tail);
    free(u->size);
}

/* The probe radius equivalent to the class's mouth and fill values; 1 if
 * the inside is wider than the mouth by min_persistence. */
static int significant(const work *w, const mm_persist_pair *pr, double *mouth, double *fill,
                       double *spread, const mm_alpha *a)
{
    double s1, s2;
    mm_persist_probe(w->p, a, pr->birth_simplex, pr->birth, w->o->probe, mouth, &s1);
    mm_persist_probe(w->p, a, pr->death_simplex, pr->death, w->o->probe, fill, &s2);
    *spread = s1 > s2 ? s1 : s2;
    return *fill - *mouth >= w->o->min_persistence;
}

/* Copies the members of piece root y as a candidate for pair k. */
static int record(work *w, size_t y, size_t k)
{
    if (w->n_cand == w->cap) {
        size_t nc = w->cap ? 2 * w->cap : 64;
        cand *c = mm_realloc_array(w->c, nc, sizeof *c);
        if (!c)
            return MM_ENOMEM;
        w->c = c;
        w->cap = nc;
    }
    cand *c = &w->c[w->n_cand];
    c->cells = mm_alloc_array(w->u.size[y], sizeof *c->cells);
    if (!c->cells)
        return MM_ENOMEM;
    c->n = 0;
    for (size_t x = y; x != MM_PERSIST_NONE; x = w->u.next[x]) {
        c->cells[c->n++] = x;
        if (w->label[x] == MM_PERSIST_NONE)
            w->label[x] = w->n_cand;
    }
    c->pair = k;
    c->root = y;
    w->n_cand++;
    return MM_OK;
}

typedef struct ranked {
    size_t rank, id;
} ranked;

static int cmp_rank_desc(const void *x, const void *y)
{
    size_t a = ((const ranked *)x)->rank, b = ((const ranked *)y)->rank;
    return a > b ? -1 : a < b;
}

/* Open triangles (value > 0) in decreasing filtration order. */
static size_t *open_triangles(const mm_persist *p, size_t *n)
{
    size_t t0 = p->n_vertices + p->n_edges, m = 0;
    ranked *r = mm_alloc_array(p->n_triangles + 1, sizeof *r);
    size_t *t = mm_alloc_array(p->n_triangles + 1, sizeof *t);
    if (!r || !t) {
        free(r);
        free(t);
        return NULL;
    }
    for (size_t i = 0; i < p->n_triangles; i++)
        if (p->value[t0 + i] > 0)
            r[m++] = (ranked){p->rank[t0 + i], t0 + i};
    qsort(r, m, sizeof *r, cmp_rank_desc);
    for (size_t i = 0; i < m; i++)
        t[i] = r[i].id;
    free(r);
    *n = m;
    return t;
}

/* Appends the members of piece root y to candidate k: a crevice narrower
 * than the pocket's mouth that joins the pocket's space only after the
 * mouth closed (so after the candidate was recorded), through a triangle
 * of a cell of the pocket. */
static int append(work *w, size_t k, size_t y)
{
    cand *c = &w->c[k];
    size_t *cells = mm_realloc_array(c->cells, c->n + w->u.size[y], sizeof *cells);
    if (!cells)
        return MM_ENOMEM;
    c->cells = cells;
    for (size_t x = y; x != MM_PERSIST_NONE; x = w->u.next[x]) {
        c->cells[c->n++] = x;
        w->label[x] = k;
    }
    return MM_OK;
}

/* The merges of the empty space above α = 0, recording every significant
 * class as a candidate. */
static int sweep(work *w, const mm_alpha *a)
{
    const mm_persist *p = w->p;
    size_t nt, nc = p->n_cells, c0 = p->n_simplices - nc, t0 = p->n_vertices + p->n_edges;
    size_t *t = open_triangles(p, &nt);
    int rc = t ? MM_OK : MM_ENOMEM;
    for (size_t i = 0; i < nt && !rc; i++) {
        size_t k = t[i] - t0, ca = p->tri_cells[2 * k], cb = p->tri_cells[2 * k + 1];
        size_t x = find(w->u.parent, ca == MM_ALPHA_INFINITE ? nc : ca);
        size_t y = find(w->u.parent, cb == MM_ALPHA_INFINITE ? nc : cb);
        if (x == y)
            continue;
        size_t cx = ca;
        if (y == nc || (x != nc && p->rank[c0 + y] > p->rank[c0 + x])) {
            size_t s = x;
            x = y;
            y = s;
            cx = cb;
        }
        /* y is the younger piece: its mouth t[i] closes first. */
        size_t pair = p->cell_pair[y];
        double m, f, s;
        if (pair != MM_PERSIST_NONE && p->pairs[pair].birth_simplex == t[i]
            && significant(w, &p->pairs[pair], &m, &f, &s, a))
            rc = record(w, y, pair);
        else if (cx != MM_ALPHA_INFINITE && w->label[cx] != MM_PERSIST_NONE)
            rc = append(w, w->label[cx], y);
        w->u.parent[y] = x;
        w->u.next[w->u.tail[x]] = y;
        w->u.tail[x] = w->u.tail[y];
        w->u.size[x] += w->u.size[y];
    }
    free(t);
    return rc;
}

static int cmp_size_t(const void *x, const void *y)
{
    size_t a = *(const size_t *)x, b = *(const size_t *)y;
    return a < b ? -1 : a > b;
}

static double tri_area(const double *xyz, const size_t *t, double centroid[3])
{
    const double *a = xyz + 3 * t[0], *b = xyz + 3 * t[1], *c = xyz + 3 * t[2];
    double u[3], v[3];
    for (int k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
        centroid[k] = (a[k] + b[k] + c[k]) / 3;
    }
    double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2],
           z = u[0] * v[1] - u[1] * v[0];
    return sqrt(x * x + y * y + z * z) / 2;
}

/* Edge key of a mouth triangle, to join the triangles of one mouth. */
typedef struct ekey {
    size_t a, b, tri;
} ekey;

static int cmp_ekey(const void *x, const void *y)
{
    const ekey *s = x, *t = y;
    if (s->a != t->a)
        return s->a < t->a ? -1 : 1;
    if (s->b != t->b)
        return s->b < t->b ? -1 : 1;
    return s->tri < t->tri ? -1 : s->tri > t->tri;
}

/* The open triangles on the boundary of the cells marked `stamp`. */
static size_t *mouth_triangles(const work *w, const size_t *cells, size_t nc, const size_t *mark,
                               size_t stamp, size_t *n)
{
    const mm_persist *p = w->p;
    size_t m = 0, t0 = p->n_vertices + p->n_edges;
    size_t *t = mm_alloc_array(4 * nc + 1, sizeof *t);
    if (!t)
        return NULL;
    for (size_t i = 0; i < nc; i++)
        for (int k = 0; k < 4; k++) {
            size_t nb = w->v.cell_neighbors[4 * cells[i] + k];
            size_t tri = p->facet_tri[4 * cells[i] + k];
            if ((nb == MM_ALPHA_INFINITE || mark[nb] != stamp) && p->value[t0 + tri] > 0)
                t[m++] = tri;
        }
    *n = m;
    return t;
}

/* Groups the mouth triangles mt[0..m) by shared edges into pk->mouths. */
static int group_mouths(const work *w, const mm_alpha *a, const size_t *mt, size_t m,
                        mm_pocket *pk)
{
    const mm_persist *p = w->p;
    size_t t0 = p->n_vertices + p->n_edges;
    ekey *e = mm_alloc_array(3 * m + 1, sizeof *e);
    size_t *parent = mm_alloc_array(m + 1, sizeof *parent), *top = NULL;
    pk->mouths = mm_calloc_array(m + 1, sizeof *pk->mouths);
    top = mm_alloc_array(m + 1, sizeof *top);
    if (!e || !parent || !pk->mouths || !top) {
        free(e);
        free(parent);
        free(top);
        return MM_ENOMEM;
    }
    static const int pr[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    for (size_t i = 0; i < m; i++) {
        parent[i] = i;
        for (int j = 0; j < 3; j++)
            e[3 * i + j] = (ekey){p->tri[3 * mt[i] + pr[j][0]], p->tri[3 * mt[i] + pr[j][1]], i};
    }
    qsort(e, 3 * m, sizeof *e, cmp_ekey);
    for (size_t i = 1; i < 3 * m; i++)
        if (e[i].a == e[i - 1].a && e[i].b == e[i - 1].b)
            parent[find(parent, e[i].tri)] = find(parent, e[i - 1].tri);
    for (size_t i = 0; i < m; i++)
        top[i] = MM_PERSIST_NONE;
    for (size_t i = 0; i < m; i++) {
        size_t r = find(parent, i);
        if (top[r] == MM_PERSIST_NONE) {
            top[r] = pk->n_mouths++;
            pk->mouths[top[r]].alpha = -INFINITY;
        }
        mm_pocket_mouth *mo = &pk->mouths[top[r]];
        double cen[3], val = p->value[t0 + mt[i]];
        mo->n_triangles++;
        mo->area += tri_area(w->v.xyz, p->tri + 3 * mt[i], cen);
        if (val > mo->alpha) {
            double sp;
            mo->alpha = val;
            mm_persist_probe(p, a, t0 + mt[i], val, w->o->probe, &mo->radius, &sp);
        }
    }
    free(e);
    free(parent);
    free(top);
    return MM_OK;
}

static int cmp_mouth(const void *x, const void *y)
{
    const mm_pocket_mouth *a = x, *b = y;
    if (a->radius != b->radius)
        return a->radius > b->radius ? -1 : 1;
    return a->area > b->area ? -1 : a->area < b->area;
}

/* Exact empty volume and bounding area of the cells (mm_ballvol_cell). */
static void sa_measure(const mm_alpha_view *av, mm_pocket *pk)
{
    double vol = 0, area = 0;
    for (size_t i = 0; i < pk->n_cells; i++) {
        const size_t *cv = av->cells + 4 * pk->cells[i];
        double q[12], r[4], e, s;
        unsigned in_v = 0, in_f = 0;
        for (int m = 0; m < 4; m++) {
            memcpy(q + 3 * m, av->xyz + 3 * cv[m], 3 * sizeof *q);
            r[m] = av->r[cv[m]];
            if (av->status[cv[m]] == MM_ALPHA_VERTEX)
                in_v |= 1u << m;
            if (av->facet_in_shape[4 * pk->cells[i] + (size_t)m])
                in_f |= 1u << m;
        }
        mm_ballvol_cell(q, r, in_v, av->cell_edge_in[pk->cells[i]], in_f, &e, &s);
        vol += e;
        area += s;
    }
    pk->sa_volume = vol > 0 ? vol : 0;
    pk->sa_area = area > 0 ? area : 0;
}

static double dot3(const double *u, const double *v)
{
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
}

/* Power distance of x to sphere i of the view. */
static double power(const mm_alpha_view *av, size_t i, const double *x)
{
    const double *c = av->xyz + 3 * i;
    double d[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
    return dot3(d, d) - av->r[i] * av->r[i];
}

/* The facet of cell c that x lies beyond the most (scaled by the facet's
 * area), or -1 if x is in c's closed tetrahedron. */
static int beyond_facet(const mm_alpha_view *av, size_t c, const double *x)
{
    const size_t *cv = av->cells + 4 * c;
    const double *p[4];
    int worst = -1;
    double most = 0;
    for (int k = 0; k < 4; k++)
        p[k] = av->xyz + 3 * cv[k];
    for (int k = 0; k < 4; k++) {
        const double *a = p[(k + 1) % 4], *b = p[(k + 2) % 4], *e = p[(k + 3) % 4];
        double u[3], v[3], n[3], pd[3], px[3];
        for (int q = 0; q < 3; q++) {
            u[q] = b[q] - a[q];
            v[q] = e[q] - a[q];
            pd[q] = p[k][q] - a[q];
            px[q] = x[q] - a[q];
        }
        n[0] = u[1] * v[2] - u[2] * v[1];
        n[1] = u[2] * v[0] - u[0] * v[2];
        n[2] = u[0] * v[1] - u[1] * v[0];
        double sd = dot3(n, pd), sx = dot3(n, px) * (sd < 0 ? -1 : 1);
        if (sx < most) {
            most = sx;
            worst = k;
        }
    }
    return worst;
}

/* 1 if x lies in a cell of the pocket: a visibility walk from cell c (it
 * ends on regular triangulations; capped at the cell count all the same). */
static int in_pocket(const work *w, const size_t *mark, size_t stamp, size_t c, const double *x)
{
    for (size_t step = 0; step <= w->v.n_cells; step++) {
        int k = beyond_facet(&w->v, c, x);
        if (k < 0)
            return mark[c] == stamp;
        c = w->v.cell_neighbors[4 * c + (size_t)k];
        if (c == MM_ALPHA_INFINITE)
            return 0;
    }
    return 0;
}

/* Keeps x as the deepest point if it is farther from the mouths' centre. */
static void consider(mm_pocket *pk, const double *x, double *best)
{
    double d[3] = {x[0] - pk->mouth_centre[0], x[1] - pk->mouth_centre[1],
                   x[2] - pk->mouth_centre[2]};
    double d2 = dot3(d, d);
    if (d2 > *best) {
        *best = d2;
        memcpy(pk->deepest, x, sizeof pk->deepest);
    }
}

/* The power vertex of cell c (equal power to its four spheres): a free
 * point, its power ρ > 0 for a cell not in the shape.  0 if degenerate. */
static int power_vertex(const mm_alpha_view *av, size_t c, double x[3])
{
    const size_t *v = av->cells + 4 * c;
    const double *p0 = av->xyz + 3 * v[0];
    double m[3][3], b[3];
    for (int i = 0; i < 3; i++) {
        const double *pi = av->xyz + 3 * v[i + 1];
        for (int k = 0; k < 3; k++)
            m[i][k] = 2 * (pi[k] - p0[k]);
        b[i] = dot3(pi, pi) - dot3(p0, p0) - av->r[v[i + 1]] * av->r[v[i + 1]]
               + av->r[v[0]] * av->r[v[0]];
    }
    double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                 - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                 + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if (fabs(det) < 1e-12)
        return 0;
    for (int k = 0; k < 3; k++) {
        double t[3][3];
        memcpy(t, m, sizeof t);
        for (int i = 0; i < 3; i++)
            t[i][k] = b[i];
        x[k] = (t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[2][1])
                - t[0][1] * (t[1][0] * t[2][2] - t[1][2] * t[2][0])
                + t[0][2] * (t[1][0] * t[2][1] - t[1][1] * t[2][0])) / det;
    }
    return 1;
}

/* The two points where the three spheres of triangle (a, b, c) meet:
 * their power point w in the plane ± sqrt(−ρ) along the normal.  0 when
 * they do not meet (ρ ≥ 0) or the triangle is degenerate. */
static int triple_points(const mm_alpha_view *av, const size_t *t, double x[2][3])
{
    const double *a = av->xyz + 3 * t[0], *b = av->xyz + 3 * t[1], *c = av->xyz + 3 * t[2];
    double u[3], v[3], n[3], ra2 = av->r[t[0]] * av->r[t[0]];
    for (int k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
    }
    double uu = dot3(u, u), uv = dot3(u, v), vv = dot3(v, v), det = 4 * (uu * vv - uv * uv);
    if (det <= 1e-12 * uu * vv)
        return 0;
    double f = uu - av->r[t[1]] * av->r[t[1]] + ra2, g = vv - av->r[t[2]] * av->r[t[2]] + ra2;
    double s = 2 * (f * vv - g * uv) / det, q = 2 * (g * uu - f * uv) / det;
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    double nn = sqrt(dot3(n, n)), w[3];
    for (int k = 0; k < 3; k++)
        w[k] = s * u[k] + q * v[k];
    double rho = dot3(w, w) - ra2;
    if (rho >= 0)
        return 0;
    double h = sqrt(-rho) / nn;
    for (int k = 0; k < 3; k++) {
        x[0][k] = a[k] + w[k] + h * n[k];
        x[1][k] = a[k] + w[k] - h * n[k];
    }
    return 1;
}

/* Where a probe centre in the pocket lies farthest from the mouths'
 * centre.  The pocket's free space (outside every inflated sphere)
 * retracts onto the power diagram, so its far points are among the power
 * vertices of its cells and the corners of its boundary, the points where
 * three spheres meet on a power edge of a facet of its cells (that edge
 * joins the power vertices of the facet's two cells, so a meeting point is
 * on it when its power to both opposite spheres is ≥ 0, and belongs to
 * the pocket's side unless the other cell is not the pocket's and lies
 * nearer).  Arcs between two spheres can bulge beyond their end corners
 * by less than a sphere's sagitta over the corners' spacing
 * (tests/test_persist_shapes.py states the bound it checks). */
static void deepest_point(const work *w, const size_t *mark, size_t stamp, mm_pocket *pk)
{
    const mm_alpha_view *av = &w->v;
    double best = -1;
    memcpy(pk->deepest, pk->mouth_centre, sizeof pk->deepest);
    for (size_t i = 0; i < pk->n_cells; i++) {
        size_t c = pk->cells[i];
        const size_t *cv = av->cells + 4 * c;
        double x[3], tp[2][3];
        if (power_vertex(av, c, x) && power(av, cv[0], x) > 0 && in_pocket(w, mark, stamp, c, x))
            consider(pk, x, &best);
        for (int k = 0; k < 4; k++) {
            size_t t[3], n = 0, nb = av->cell_neighbors[4 * c + (size_t)k], e = MM_ALPHA_INFINITE;
            for (int j = 0; j < 4; j++)
                if (j != k)
                    t[n++] = cv[j];
            if (!triple_points(av, t, tp))
                continue;
            if (nb != MM_ALPHA_INFINITE)
                for (int j = 0; j < 4; j++) {
                    size_t y = av->cells[4 * nb + (size_t)j];
                    if (y != t[0] && y != t[1] && y != t[2])
                        e = y;
                }
            int ok[2];
            double gd[2];
            for (int j = 0; j < 2; j++) {
                gd[j] = power(av, cv[k], tp[j]);
                ok[j] = gd[j] >= 0 && (e == MM_ALPHA_INFINITE || power(av, e, tp[j]) >= 0);
            }
            int theirs = nb == MM_ALPHA_INFINITE || mark[nb] != stamp;
            for (int j = 0; j < 2; j++)
                if (ok[j] && !(theirs && ok[1 - j] && gd[j] > gd[1 - j])
                    && in_pocket(w, mark, stamp, c, tp[j]))
                    consider(pk, tp[j], &best);
        }
    }
    double d = best > 0 ? sqrt(best) : 0;
    pk->depth = d;
}

/* Lining spheres, mouth centroid and depth. */
static int lining_depth(const work *w, const size_t *mt, size_t m, const size_t *mark,
                        size_t stamp, mm_pocket *pk)
{
    const mm_alpha_view *av = &w->v;
    size_t n = 0, *l = mm_alloc_array(4 * pk->n_cells + 1, sizeof *l);
    if (!l)
        return MM_ENOMEM;
    for (size_t i = 0; i < pk->n_cells; i++)
        for (int k = 0; k < 4; k++)
            if (av->status[av->cells[4 * pk->cells[i] + k]] == MM_ALPHA_VERTEX)
                l[n++] = av->cells[4 * pk->cells[i] + k];
    qsort(l, n, sizeof *l, cmp_size_t);
    pk->n_lining = 0;
    for (size_t i = 0; i < n; i++)
        if (i == 0 || l[i] != l[i - 1])
            l[pk->n_lining++] = l[i];
    pk->lining = l;
    double sum = 0, c[3] = {0, 0, 0};
    for (size_t i = 0; i < m; i++) {
        double cen[3], ar = tri_area(av->xyz, w->p->tri + 3 * mt[i], cen);
        for (int k = 0; k < 3; k++)
            c[k] += ar * cen[k];
        sum += ar;
    }
    for (int k = 0; k < 3; k++)
        pk->mouth_centre[k] = sum > 0 ? c[k] / sum : c[k];
    deepest_point(w, mark, stamp, pk);
    return MM_OK;
}

/* Fills pk from candidate c (its cells are taken over). */
static int make_pocket(const work *w, const mm_alpha *a, cand *c, size_t *mark, size_t stamp,
                       mm_pocket *pk)
{
    const mm_persist_pair *pr = &w->p->pairs[c->pair];
    size_t m;
    memset(pk, 0, sizeof *pk);
    pk->pair = c->pair;
    pk->parent = MM_PERSIST_NONE;
    pk->birth = pr->birth;
    pk->death = pr->death;
    significant(w, pr, &pk->mouth_radius, &pk->fill_radius, &pk->spread, a);
    pk->persistence = pk->fill_radius - pk->mouth_radius;
    qsort(c->cells, c->n, sizeof *c->cells, cmp_size_t);
    pk->cells = c->cells;
    pk->n_cells = c->n;
    c->cells = NULL;
    pk->ms_volume = pk->ms_area = NAN;
    for (size_t i = 0; i < pk->n_cells; i++)
        mark[pk->cells[i]] = stamp;
    size_t *mt = mouth_triangles(w, pk->cells, pk->n_cells, mark, stamp, &m);
    int rc = mt ? group_mouths(w, a, mt, m, pk) : MM_ENOMEM;
    if (!rc)
        rc = lining_depth(w, mt, m, mark, stamp, pk);
    free(mt);
    if (rc)
        return rc;
    qsort(pk->mouths, pk->n_mouths, sizeof *pk->mouths, cmp_mouth);
    for (size_t i = 0; i < pk->n_mouths; i++)
        pk->mouth_area += pk->mouths[i].area;
    pk->narrowest_mouth = pk->n_mouths ? pk->mouths[pk->n_mouths - 1].radius : NAN;
    sa_measure(&w->v, pk);
    return MM_OK;
}

static int cmp_pocket(const void *x, const void *y)
{
    const mm_pocket *a = x, *b = y;
    if (a->persistence != b->persistence)
        return a->persistence > b->persistence ? -1 : 1;
    if (a->sa_volume != b->sa_volume)
        return a->sa_volume > b->sa_volume ? -1 : 1;
    return a->pair < b->pair ? -1 : a->pair > b->pair;
}

/* Parent links, after ranking: the smallest other pocket holding one of a
 * pocket's cells (pockets are nested or disjoint). */
static void link_parents(mm_pockets *ps)
{
    for (size_t i = 0; i < ps->n; i++) {
        mm_pocket *pk = &ps->pockets[i];
        size_t cell = pk->cells[0], best = MM_PERSIST_NONE;
        for (size_t j = 0; j < ps->n; j++) {
            const mm_pocket *q = &ps->pockets[j];
            if (j == i || q->n_cells <= pk->n_cells
                || !bsearch(&cell, q->cells, q->n_cells, sizeof cell, cmp_size_t))
                continue;
            if (best == MM_PERSIST_NONE || q->n_cells < ps->pockets[best].n_cells)
                best = j;
        }
        pk->parent = best;
    }
}

/* The accepted candidates (open at α = 0: their piece ends in the
 * outside's) as pockets. */
static int build_pockets(work *w, const mm_alpha *a, mm_pockets *ps)
{
    size_t nc = w->p->n_cells, out = find(w->u.parent, nc);
    size_t *mark = mm_alloc_array(nc + 1, sizeof *mark);
    ps->pockets = mm_calloc_array(w->n_cand + 1, sizeof *ps->pockets);
    if (!mark || !ps->pockets) {
        free(mark);
        return MM_ENOMEM;
    }
    for (size_t i = 0; i < nc; i++)
        mark[i] = MM_PERSIST_NONE;
    int rc = MM_OK;
    for (size_t i = 0; i < w->n_cand && !rc; i++) {
        if (find(w->u.parent, w->c[i].root) != out)
            continue;
        rc = make_pocket(w, a, &w->c[i], mark, i, &ps->pockets[ps->n]);
        ps->n++;
    }
    free(mark);
    return rc;
}

int mm_pockets_compute(const mm_alpha *a, const mm_persist *p, const mm_pocket_opts *o,
                       mm_pockets **out, mm_err *err)
{
    work w;
    memset(&w, 0, sizeof w);
    w.p = p;
    w.o = o;
    mm_alpha_get_view(a, &w.v);
    if (p->n_cells != (w.v.dim == 3 ? w.v.n_cells : 0))
        return mm_err_set(err, MM_EINVAL, "pockets: the diagram is not of this alpha-shape");
    mm_pockets *ps = calloc(1, sizeof *ps);
    w.label = mm_alloc_array(p->n_cells + 1, sizeof *w.label);
    int rc = ps && w.label ? pieces_init(&w.u, p->n_cells) : MM_ENOMEM;
    for (size_t i = 0; !rc && i < p->n_cells; i++)
        w.label[i] = MM_PERSIST_NONE;
    if (!rc)
        rc = sweep(&w, a);
    if (!rc)
        rc = build_pockets(&w, a, ps);
    if (!rc) {
        qsort(ps->pockets, ps->n, sizeof *ps->pockets, cmp_pocket);
        link_parents(ps);
        *out = ps;
        ps = NULL;
    } else {
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    for (size_t i = 0; i < w.n_cand; i++)
        free(w.c[i].cells);
    free(w.c);
    free(w.label);
    pieces_free(&w.u);
    mm_pockets_free(ps);
    return rc;
}

void mm_pockets_free(mm_pockets *ps)
{
    if (!ps)
        return;
    for (size_t i = 0; i < ps->n; i++) {
        free(ps->pockets[i].cells);
        free(ps->pockets[i].mouths);
        free(ps->pockets[i].lining);
    }
    free(ps->pockets);
    free(ps);
}
