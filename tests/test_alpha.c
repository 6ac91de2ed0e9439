/* tests/test_alpha.c — the regular triangulation and zero alpha-shape
 * (core/alpha) against closed-form geometry: orthogonal spheres computed
 * here by hand, the Euler characteristic of a triangulated convex hull,
 * degenerate inputs, hidden spheres, and invariance under reordering. */
#include "core/alpha.h"
#include "core/topology.h"
#include "core/unionfind.h"

#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

#include "tests/check.h"
#include "tests/topology_shapes.h"

/* Squared radius of the smallest sphere orthogonal to the 4 weighted points
 * (centres p, weights r²): its centre x solves 2(p_i − p_0)·x = |p_i|² −
 * |p_0|² − r_i² + r_0², and its radius² is |x − p_0|² − r_0². */
static double ortho_radius2(const double *p[4], const double *r)
{
    double a[3][4];
    for (int i = 0; i < 3; i++) {
        double n0 = 0, n1 = 0;
        for (int k = 0; k < 3; k++) {
            a[i][k] = 2 * (p[i + 1][k] - p[0][k]);
            n0 += p[0][k] * p[0][k];
            n1 += p[i + 1][k] * p[i + 1][k];
        }
        a[i][3] = n1 - n0 - r[i + 1] * r[i + 1] + r[0] * r[0];
    }
    for (int c = 0; c < 3; c++) { /* Gaussian elimination, partial pivot */
        int piv = c;
        for (int i = c + 1; i < 3; i++)
            if (fabs(a[i][c]) > fabs(a[piv][c]))
                piv = i;
        for (int k = 0; k < 4; k++) {
            double t = a[c][k];
            a[c][k] = a[piv][k];
            a[piv][k] = t;
        }
        for (int i = 0; i < 3; i++) {
            if (i == c)
                continue;
            double f = a[i][c] / a[c][c];
            for (int k = 0; k < 4; k++)
                a[i][k] -= f * a[c][k];
        }
    }
    double d2 = 0;
    for (int k = 0; k < 3; k++) {
        double x = a[k][3] / a[k][k] - p[0][k];
        d2 += x * x;
    }
    return d2 - r[0] * r[0];
}

static mm_alpha *make(size_t n, const double *xyz, const double *r,
                      mm_alpha_view *v)
{
    mm_alpha *a = NULL;
    mm_err err;
    int rc = mm_alpha_create(n, xyz, r, &a, &err);
    CHECK_MSG(rc == MM_OK, "%s", rc == MM_OK ? "" : err.msg);
    if (a)
        mm_alpha_get_view(a, v);
    return a;
}

static void test_empty_and_single(void)
{
    mm_alpha_view v;
    mm_alpha *a = make(0, NULL, NULL, &v);
    if (a) {
        CHECK_INT(v.dim, -1);
        CHECK_INT(v.n_vertices + v.n_edges + v.n_cells, 0);
    }
    mm_alpha_free(a);
    double p[3] = {1, 2, 3}, r = 1.5;
    a = make(1, p, &r, &v);
    if (a) {
        CHECK_INT(v.dim, 0);
        CHECK_INT(v.n_vertices, 1);
        CHECK_INT(v.status[0], MM_ALPHA_VERTEX);
        CHECK_INT(v.n_edges, 0);
    }
    mm_alpha_free(a);
    mm_alpha_free(NULL);
}

/* Two balls: the edge is in the shape exactly when they overlap. */
static void test_two(void)
{
    double p[6] = {0, 0, 0, 2, 0, 0}, r[2];
    for (int k = 0; k < 2; k++) {
        mm_alpha_view v;
        r[0] = r[1] = k ? 1.01 : 0.99;
        mm_alpha *a = make(2, p, r, &v);
        if (!a)
            continue;
        CHECK_INT(v.dim, 1);
        CHECK_INT(v.n_tri_edges, 1);
        CHECK_INT(v.n_edges, k);
        mm_alpha_free(a);
    }
}

/* Three equal balls at the corners of an equilateral triangle of side s:
 * each edge is in iff s/2 <= r, the triangle iff its circumradius s/√3 <=
 * r (an equilateral triangle's third vertex never attaches to an edge). */
static void test_triangle(void)
{
    static const double radii[3] = {0.99, 1.1, 1.2};
    double s = 2, p[9] = {0, 0, 0, s, 0, 0, s / 2, s * sqrt(3) / 2, 0};
    for (int k = 0; k < 3; k++) {
        double r[3] = {radii[k], radii[k], radii[k]};
        mm_alpha_view v;
        mm_alpha *a = make(3, p, r, &v);
        if (!a)
            continue;
        CHECK_INT(v.dim, 2);
        CHECK_INT(v.n_edges, radii[k] >= s / 2 ? 3 : 0);
        CHECK_INT(v.n_triangles, radii[k] >= s / sqrt(3) ? 1 : 0);
        CHECK_INT(v.n_cells, 0);
        mm_alpha_free(a);
    }
}

/* A flat obtuse triangle: the apex lies inside the base edge's orthogonal
 * sphere, so that edge is attached and only in the shape with the
 * triangle; the triangle's own orthogonal sphere decides. */
static void test_attached_edge(void)
{
    double p[9] = {-2, 0, 0, 2, 0, 0, 0, 0.3, 0};
    double r[3] = {1.5, 1.5, 1.0};
    mm_alpha_view v;
    mm_alpha *a = make(3, p, r, &v);
    if (!a)
        return;
    /* circumcentre-like point equidistant in power: on x = 0, y = y0 with
     * y0² + 4 − 2.25 = (y0 − 0.3)² − 1 -> y0 = (0.09 − 1 − 1.75) / 0.6 */
    double y0 = (0.09 - 1 - 1.75) / 0.6;
    double rho2 = y0 * y0 + 4 - 2.25;
    CHECK_INT(v.n_triangles, rho2 <= 0 ? 1 : 0);
    /* the two short edges overlap; the long one (radius² 4 − 2.25 > 0,
     * apex attached) only comes with the triangle */
    CHECK_INT(v.n_edges, rho2 <= 0 ? 3 : 2);
    mm_alpha_free(a);
}

static void test_collinear(void)
{
    double p[15], r[5];
    for (int i = 0; i < 5; i++) {
        p[3 * i] = p[3 * i + 1] = p[3 * i + 2] = 1.5 * i;
        r[i] = i == 2 ? 0.5 : 1.3;
    }
    mm_alpha_view v;
    mm_alpha *a = make(5, p, r, &v);
    if (!a)
        return;
    /* spacing 1.5·√3 = 2.598 < 1.3 + 1.3, > 1.3 + 0.5 */
    CHECK_INT(v.dim, 1);
    CHECK_INT(v.n_tri_edges, 4);
    CHECK_INT(v.n_edges, 2);
    if (v.n_edges == 2) {
        CHECK(v.edges[0] == 0 && v.edges[1] == 1);
        CHECK(v.edges[2] == 3 && v.edges[3] == 4);
    }
    CHECK_INT(v.n_triangles, 0);
    mm_alpha_free(a);
}

/* Duplicates and concentric smaller balls are hidden; the lower index of
 * identical spheres is the one kept. */
static void test_hidden(void)
{
    double p[15] = {0, 0, 0, 0, 0, 0, 3, 0, 0, 3, 0, 0, 0, 3, 0};
    double r[5] = {1, 1, 2, 0.5, 1};
    mm_alpha_view v;
    mm_alpha *a = make(5, p, r, &v);
    if (!a)
        return;
    CHECK_INT(v.status[0], MM_ALPHA_VERTEX);
    CHECK_INT(v.status[1], MM_ALPHA_HIDDEN);
    CHECK_INT(v.status[2], MM_ALPHA_VERTEX);
    CHECK_INT(v.status[3], MM_ALPHA_HIDDEN);
    CHECK_INT(v.status[4], MM_ALPHA_VERTEX);
    CHECK_INT(v.n_hidden, 2);
    CHECK_INT(v.n_vertices, 3);
    CHECK_INT(v.dim, 2);
    for (size_t e = 0; e < 2 * v.n_tri_edges; e++)
        CHECK(v.tri_edges[e] != 1 && v.tri_edges[e] != 3);
    mm_alpha_free(a);
    /* -0 is the same centre as 0: of two equal balls there, the higher
     * index is the hidden one, in every placement among three others */
    static const double other[3][3] = {{3, 0, 0}, {0, 3, 0}, {0, 0, 3}};
    double s[5] = {1, 1, 1, 1, 1};
    for (int neg = 0; neg < 5; neg++)
        for (int pos = 0; pos < 5; pos++) {
            double q[15] = {0};
            if (neg == pos)
                continue;
            for (int i = 0, o = 0; i < 5; i++)
                if (i == neg)
                    q[3 * i] = -0.0;
                else if (i != pos)
                    memcpy(q + 3 * i, other[o++], sizeof other[0]);
            a = make(5, q, s, &v);
            if (!a)
                continue;
            CHECK_INT(v.status[neg < pos ? neg : pos], MM_ALPHA_VERTEX);
            CHECK_INT(v.status[neg < pos ? pos : neg], MM_ALPHA_HIDDEN);
            CHECK_INT(v.n_hidden, 1);
            mm_alpha_free(a);
        }
}

/* A small ball among six large ones: it is inside their union and its
 * power cell is empty (for any x, the large ball on x's side is closer in
 * power), so the triangulation hides it. */
static void test_hidden_by_neighbours(void)
{
    double p[21] = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0,
                    0, 0, 1, 0, 0, -1, 0.1, 0, 0};
    double r[7] = {2, 2, 2, 2, 2, 2, 0.2};
    mm_alpha_view v;
    mm_alpha *a = make(7, p, r, &v);
    if (!a)
        return;
    CHECK_INT(v.dim, 3);
    CHECK_INT(v.status[6], MM_ALPHA_HIDDEN);
    CHECK_INT(v.n_hidden, 1);
    CHECK_INT(v.n_vertices, 6);
    mm_alpha_free(a);
}

/* A small ball whose centre is power-closer to its two big neighbours than
 * to itself, and whose edges are attached to a triangle with a positive
 * orthogonal radius² (0.0069, worked out by hand): left out of the shape,
 * in the planar code path and, with a far fifth ball, in CGAL's 3D one. */
static void test_exterior_vertex(void)
{
    double p[15] = {0, 0, 0, 1, 0, 0, 5, 0, 0, 0.5, 0.5, 0, 0.3, 0.2, 9};
    double r[5] = {0.8, 0.8, 0.8, 0.1, 0.01};
    for (size_t n = 4; n <= 5; n++) {
        mm_alpha_view v;
        mm_alpha *a = make(n, p, r, &v);
        if (!a)
            continue;
        CHECK_INT(v.dim, n == 4 ? 2 : 3);
        CHECK_INT(v.status[3], MM_ALPHA_EXTERIOR);
        CHECK_INT(v.status[0], MM_ALPHA_VERTEX);
        CHECK_INT(v.n_vertices, n - 1);
        CHECK_INT(v.n_edges, 1);
        CHECK_INT(v.n_triangles, 0);
        mm_alpha_free(a);
    }
}

static unsigned long lcg(unsigned long *s)
{
    *s = *s * 6364136223846793005UL + 1442695040888963407UL;
    return *s >> 33;
}

static double uniform(unsigned long *s)
{
    return (double)lcg(s) / 2147483648.0;
}

#define NRAND 300

static void random_spheres(unsigned long seed, double *p, double *r)
{
    for (int i = 0; i < NRAND; i++) {
        for (int k = 0; k < 3; k++)
            p[3 * i + k] = 10 * uniform(&seed);
        r[i] = 0.3 + 1.0 * uniform(&seed);
    }
}

/* Cells: symmetric adjacency over shared facets, consistent facet flags,
 * the alpha-shape's tetrahedra are the cells whose orthogonal sphere
 * (computed here) has radius² <= 0, and V − E + F − C = 1 (a triangulated
 * ball). */
static void check_cells(const mm_alpha_view *v)
{
    size_t hull = 0, in = 0;
    for (size_t c = 0; c < v->n_cells; c++) {
        const size_t *cv = v->cells + 4 * c;
        const double *p[4];
        double rr[4];
        for (int k = 0; k < 4; k++) {
            p[k] = v->xyz + 3 * cv[k];
            rr[k] = v->r[cv[k]];
        }
        int ours = ortho_radius2(p, rr) <= 0;
        CHECK_INT(v->cell_in_shape[c], ours);
        in += ours;
        for (int k = 0; k < 4; k++) {
            size_t nb = v->cell_neighbors[4 * c + (size_t)k];
            if (v->cell_in_shape[c])
                CHECK(v->facet_in_shape[4 * c + (size_t)k]);
            if (nb == MM_ALPHA_INFINITE) {
                hull++;
                continue;
            }
            int back = -1, shared = 0;
            for (int j = 0; j < 4; j++)
                if (v->cell_neighbors[4 * nb + (size_t)j] == c)
                    back = j;
            for (int i = 0; i < 4; i++)
                for (int j = 0; j < 4; j++)
                    shared += i != k && cv[i] == v->cells[4 * nb + (size_t)j];
            CHECK(back >= 0);
            CHECK_INT(shared, 3);
            if (back >= 0)
                CHECK_INT(v->facet_in_shape[4 * c + (size_t)k],
                          v->facet_in_shape[4 * nb + (size_t)back]);
        }
    }
    CHECK_INT(in, v->n_tetrahedra);
    size_t facets = (4 * v->n_cells + hull) / 2;
    CHECK_INT((long)(v->n_spheres - v->n_hidden) - (long)v->n_tri_edges +
                  (long)facets - (long)v->n_cells, 1);
}

static void test_random_cells(void)
{
    static double p[3 * NRAND], r[NRAND];
    random_spheres(7, p, r);
    mm_alpha_view v;
    mm_alpha *a = make(NRAND, p, r, &v);
    if (!a)
        return;
    CHECK_INT(v.dim, 3);
    CHECK(v.n_cells > 0);
    CHECK(v.n_tetrahedra > 0 && v.n_tetrahedra < v.n_cells);
    check_cells(&v);
    int ordered = 1;
    for (size_t t = 1; t < v.n_triangles; t++) {
        const size_t *x = v.triangles + 3 * (t - 1), *y = x + 3;
        ordered = ordered && x[1] > x[0] && x[2] > x[1] &&
                  (x[0] < y[0] || (x[0] == y[0] && (x[1] < y[1] ||
                                   (x[1] == y[1] && x[2] < y[2]))));
    }
    CHECK(ordered);
    mm_alpha_free(a);
}

static int cmp_tuple4(const void *x, const void *y)
{
    const size_t *a = x, *b = y;
    for (int k = 0; k < 4; k++)
        if (a[k] != b[k])
            return a[k] < b[k] ? -1 : 1;
    return 0;
}

static void sort4(size_t *t)
{
    for (int i = 1; i < 4; i++)
        for (int j = i; j > 0 && t[j - 1] > t[j]; j--) {
            size_t s = t[j];
            t[j] = t[j - 1];
            t[j - 1] = s;
        }
}

/* The same spheres in another order give the same complex, renamed. */
static void test_order_invariance(void)
{
    static double p[3 * NRAND], r[NRAND], q[3 * NRAND], s[NRAND];
    static size_t perm[NRAND];
    unsigned long seed = 99;
    random_spheres(11, p, r);
    for (size_t i = 0; i < NRAND; i++)
        perm[i] = i;
    for (size_t i = NRAND - 1; i > 0; i--) {
        size_t j = lcg(&seed) % (i + 1), t = perm[i];
        perm[i] = perm[j];
        perm[j] = t;
    }
    for (size_t i = 0; i < NRAND; i++) { /* new sphere i is old perm[i] */
        memcpy(q + 3 * i, p + 3 * perm[i], 3 * sizeof *q);
        s[i] = r[perm[i]];
    }
    mm_alpha_view v1, v2;
    mm_alpha *a1 = make(NRAND, p, r, &v1), *a2 = make(NRAND, q, s, &v2);
    size_t *mapped = a2 ? malloc((4 * v2.n_cells + 1) * sizeof *mapped) : NULL;
    if (a1 && a2 && mapped) {
        CHECK_INT(v1.n_cells, v2.n_cells);
        CHECK_INT(v1.n_tetrahedra, v2.n_tetrahedra);
        CHECK_INT(v1.n_triangles, v2.n_triangles);
        CHECK_INT(v1.n_edges, v2.n_edges);
        for (size_t c = 0; c < v2.n_cells; c++) {
            for (int k = 0; k < 4; k++)
                mapped[4 * c + (size_t)k] = perm[v2.cells[4 * c + (size_t)k]];
            sort4(mapped + 4 * c);
        }
        qsort(mapped, v2.n_cells, 4 * sizeof *mapped, cmp_tuple4);
        if (v1.n_cells == v2.n_cells)
            CHECK(memcmp(mapped, v1.cells,
                         4 * v1.n_cells * sizeof *mapped) == 0);
    }
    free(mapped);
    mm_alpha_free(a1);
    mm_alpha_free(a2);
}

static void test_deterministic(void)
{
    static double p[3 * NRAND], r[NRAND];
    random_spheres(5, p, r);
    mm_alpha_view v1, v2;
    mm_alpha *a1 = make(NRAND, p, r, &v1), *a2 = make(NRAND, p, r, &v2);
    if (a1 && a2) {
        CHECK_INT(v1.n_cells, v2.n_cells);
        CHECK_INT(v1.n_triangles, v2.n_triangles);
        if (v1.n_cells == v2.n_cells) {
            CHECK(!memcmp(v1.cells, v2.cells, 4 * v1.n_cells * sizeof(size_t)));
            CHECK(!memcmp(v1.cell_neighbors, v2.cell_neighbors,
                          4 * v1.n_cells * sizeof(size_t)));
            CHECK(!memcmp(v1.facet_in_shape, v2.facet_in_shape,
                          4 * v1.n_cells));
        }
        if (v1.n_triangles == v2.n_triangles)
            CHECK(!memcmp(v1.triangles, v2.triangles,
                          3 * v1.n_triangles * sizeof(size_t)));
    }
    mm_alpha_free(a1);
    mm_alpha_free(a2);
}

/* The exact cubic lattice is as degenerate as input gets (8 cospherical
 * points per cube): the complex must still be consistent. */
static void test_degenerate_lattice(void)
{
    static double p[3 * 2000], r[2000];
    double c[3] = {0, 0, 0};
    size_t n = shapes_blob(3.0, 1.0, 0.0, c, 2000, p, r);
    mm_alpha_view v;
    mm_alpha *a = make(n, p, r, &v);
    if (!a)
        return;
    CHECK_INT(v.dim, 3);
    CHECK_INT(v.n_hidden, 0);
    check_cells(&v);
    mm_alpha_free(a);
}

static void test_errors(void)
{
    double p[6] = {0, 0, 0, 1, 0, 0}, r[2] = {1, -1};
    mm_alpha *a = NULL;
    mm_err err;
    CHECK_INT(mm_alpha_create(2, p, r, &a, &err), MM_EINVAL);
    CHECK(a == NULL);
    CHECK(strstr(err.msg, "sphere 1") != NULL);
    r[1] = 1;
    p[4] = NAN;
    CHECK_INT(mm_alpha_create(2, p, r, &a, &err), MM_EINVAL);
    CHECK_INT(mm_alpha_create(2, NULL, r, &a, &err), MM_EINVAL);
    CHECK(a == NULL);
    /* Finite numbers whose squares are not: the weight r² (or a squared
     * coordinate) would reach GMP as infinity and crash it (SIGFPE). */
    p[4] = 0;
    r[0] = 1e300;
    CHECK_INT(mm_alpha_create(2, p, r, &a, &err), MM_EINVAL);
    CHECK(strstr(err.msg, "square") != NULL);
    r[0] = 1;
    p[0] = -1e300;
    CHECK_INT(mm_alpha_create(2, p, r, &a, &err), MM_EINVAL);
    CHECK(a == NULL);
}

/* The components of the spheres joined by the given edges, as each
 * sphere's lowest-index partner (written at comp, n entries). */
static void edge_components(size_t n, const size_t *edges, size_t ne,
                            size_t *comp)
{
    for (size_t i = 0; i < n; i++)
        comp[i] = i;
    for (int pass = 0; pass < 64; pass++) /* relax to the fixed point */
        for (size_t e = 0; e < ne; e++) {
            size_t a = edges[2 * e], b = edges[2 * e + 1];
            size_t m = comp[a] < comp[b] ? comp[a] : comp[b];
            comp[a] = comp[b] = m;
        }
    for (size_t i = 0; i < n; i++)
        while (comp[comp[i]] != comp[i])
            comp[i] = comp[comp[i]];
}

/* Lean cell c against full cell fc (same spheres): flags, edge masks and
 * neighbours (a lean neighbour index maps to the same full cell; an
 * unlisted one to a cell of the shape or of another complement
 * component). */
static void same_cell(const mm_alpha_view *l, size_t c, const mm_alpha_view *f,
                      size_t fc, const size_t *place)
{
    CHECK(!memcmp(l->cells + 4 * c, f->cells + 4 * fc, 4 * sizeof(size_t)));
    CHECK(!memcmp(l->facet_in_shape + 4 * c, f->facet_in_shape + 4 * fc, 4));
    CHECK_INT(l->cell_edge_in[c], f->cell_edge_in[fc]);
    CHECK(!f->cell_in_shape[fc] && !l->cell_in_shape[c]);
    for (int k = 0; k < 4; k++) {
        size_t ln = l->cell_neighbors[4 * c + k], fn = f->cell_neighbors[4 * fc + k];
        if (ln == MM_ALPHA_UNLISTED)
            CHECK(fn != MM_ALPHA_INFINITE && place[fn] == (size_t)-1 &&
                  f->facet_in_shape[4 * fc + k]);
        else if (ln == MM_ALPHA_INFINITE)
            CHECK(fn == MM_ALPHA_INFINITE);
        else
            CHECK(fn != MM_ALPHA_INFINITE && place[fn] == ln);
    }
}

/* The lean mode counts what it does not list: the same vertices, counts of
 * edges, triangles and tetrahedra, sphere status and components as the
 * full mode; its cells are exactly the full mode's cells of the voids,
 * with the same flags, masks and adjacency. */
static void lean_against_full(size_t n, const double *xyz, const double *r)
{
    mm_err err;
    mm_alpha *full = NULL, *lean = NULL;
    mm_topology *ft = NULL;
    CHECK(mm_alpha_create(n, xyz, r, &full, &err) == MM_OK);
    CHECK(mm_alpha_create_flags(n, xyz, r, MM_ALPHA_LEAN, &lean, &err) == MM_OK);
    CHECK(full && mm_topology_compute(full, &ft, &err) == MM_OK);
    if (!full || !lean || !ft)
        goto done;
    mm_alpha_view f, l;
    mm_alpha_get_view(full, &f);
    mm_alpha_get_view(lean, &l);
    CHECK_INT(l.n_vertices, f.n_vertices);
    CHECK_INT(l.n_shape_edges, f.n_edges);
    CHECK_INT(f.n_shape_edges, f.n_edges);
    CHECK_INT(l.n_triangles, f.n_triangles);
    CHECK_INT(l.n_tetrahedra, f.n_tetrahedra);
    CHECK(l.n_edges < n);
    CHECK(memcmp(l.vertices, f.vertices, f.n_vertices * sizeof *f.vertices) == 0);
    CHECK(memcmp(l.status, f.status, n) == 0);
    size_t *cl = malloc(n * sizeof *cl), *cf = malloc(n * sizeof *cf);
    size_t *place = malloc((f.n_cells + 1) * sizeof *place);
    edge_components(n, l.edges, l.n_edges, cl);
    edge_components(n, f.edges, f.n_edges, cf);
    CHECK(!memcmp(cl, cf, n * sizeof *cl));
    for (size_t c = 0; c < f.n_cells; c++)
        place[c] = (size_t)-1;
    size_t nv = ft->void_start[ft->n_voids], m = 0;
    CHECK_INT(l.n_cells, nv);
    /* the full mode's void cells in ascending order are the lean list */
    for (size_t c = 0; c < f.n_cells; c++)
        for (size_t i = 0; i < nv; i++)
            if (ft->void_cells[i] == c)
                place[c] = m++;
    for (size_t c = 0; c < f.n_cells; c++)
        if (place[c] != (size_t)-1 && place[c] < l.n_cells)
            same_cell(&l, place[c], &f, c, place);
    free(cl);
    free(cf);
    free(place);
done:
    mm_topology_free(ft);
    mm_alpha_free(full);
    mm_alpha_free(lean);
}

static void test_lean_equals_full(void)
{
    unsigned seed = 99;
    for (int trial = 0; trial < 6; trial++) {
        size_t n = 40 + 60 * (size_t)trial;
        double *xyz = malloc(3 * n * sizeof *xyz), *r = malloc(n * sizeof *r);
        for (size_t i = 0; i < n; i++) {
            for (int k = 0; k < 3; k++) {
                seed = seed * 1103515245u + 12345u;
                xyz[3 * i + k] = 12.0 * (double)(seed >> 8) / 16777216.0;
            }
            seed = seed * 1103515245u + 12345u;
            r[i] = 1.0 + 0.8 * (double)(seed >> 8) / 16777216.0;
        }
        lean_against_full(n, xyz, r);
        free(xyz);
        free(r);
    }
    /* two hollow shells and a blob: voids, hence listed cells */
    static double xyz[3 * 700], r[700];
    double c1[3] = {0, 0, 0}, c2[3] = {30, 1, 2}, c3[3] = {-20, 5, 0};
    shapes_shell(200, 6, c1, xyz, r);
    shapes_shell(150, 5, c2, xyz + 600, r + 200);
    size_t nb = shapes_blob(4, 1.45, 0.01, c3, 300, xyz + 1050, r + 350);
    lean_against_full(350 + nb, xyz, r);
}

/* Threads of this process now (/proc/self/status), 0 when unknown. */
static long thread_count(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    long n = 0;
    while (f && fgets(line, sizeof line, f))
        if (strncmp(line, "Threads:", 8) == 0)
            n = strtol(line + 8, NULL, 10);
    if (f)
        fclose(f);
    return n;
}

/* Each sphere's component under the edges, as the component's lowest
 * sphere (a union-find: the edges come in any order). */
static void forest_components(size_t n, const size_t *edges, size_t ne,
                              size_t *comp, size_t *low)
{
    for (size_t i = 0; i < n; i++)
        comp[i] = i;
    for (size_t e = 0; e < ne; e++)
        mm_uf_union(comp, edges[2 * e], edges[2 * e + 1]);
    for (size_t i = 0; i < n; i++)
        low[i] = n;
    for (size_t i = 0; i < n; i++) {
        size_t root = mm_uf_find(comp, i);
        if (low[root] > i)
            low[root] = i;
    }
    for (size_t i = 0; i < n; i++)
        comp[i] = low[mm_uf_find(comp, i)];
}

#define SAME_ARRAY(x, y, count, size) \
    CHECK((count) == 0 || !memcmp((x), (y), (size_t)(count) * (size)))

/* Two views of the same spheres hold the same arrays; the lean mode's
 * spanning forest may differ, its components may not. */
static void same_view(const mm_alpha_view *a, const mm_alpha_view *b, int lean)
{
    CHECK_INT(a->dim, b->dim);
    CHECK_INT(a->n_hidden, b->n_hidden);
    CHECK_INT(a->n_vertices, b->n_vertices);
    CHECK_INT(a->n_edges, b->n_edges);
    CHECK_INT(a->n_shape_edges, b->n_shape_edges);
    CHECK_INT(a->n_triangles, b->n_triangles);
    CHECK_INT(a->n_tetrahedra, b->n_tetrahedra);
    CHECK_INT(a->n_tri_edges, b->n_tri_edges);
    CHECK_INT(a->n_cells, b->n_cells);
    if (a->n_vertices != b->n_vertices || a->n_edges != b->n_edges ||
        a->n_cells != b->n_cells || a->n_tri_edges != b->n_tri_edges)
        return;
    size_t n = a->n_spheres, z = sizeof(size_t);
    SAME_ARRAY(a->status, b->status, n, 1);
    SAME_ARRAY(a->vertices, b->vertices, a->n_vertices, z);
    SAME_ARRAY(a->tri_edges, b->tri_edges, a->n_tri_edges, 2 * z);
    SAME_ARRAY(a->cells, b->cells, a->n_cells, 4 * z);
    SAME_ARRAY(a->cell_neighbors, b->cell_neighbors, a->n_cells, 4 * z);
    SAME_ARRAY(a->cell_in_shape, b->cell_in_shape, a->n_cells, 1);
    SAME_ARRAY(a->facet_in_shape, b->facet_in_shape, a->n_cells, 4);
    SAME_ARRAY(a->cell_edge_in, b->cell_edge_in, a->n_cells, 1);
    if (!lean) {
        SAME_ARRAY(a->edges, b->edges, a->n_edges, 2 * z);
        SAME_ARRAY(a->triangles, b->triangles, a->n_triangles, 3 * z);
        SAME_ARRAY(a->tetrahedra, b->tetrahedra, a->n_tetrahedra, 4 * z);
        return;
    }
    size_t *ca = malloc(n * z), *cb = malloc(n * z), *low = malloc(n * z);
    CHECK(ca && cb && low);
    if (ca && cb && low) {
        forest_components(n, a->edges, a->n_edges, ca, low);
        forest_components(n, b->edges, b->n_edges, cb, low);
        CHECK(!memcmp(ca, cb, n * z));
    }
    free(ca);
    free(cb);
    free(low);
}

/* The spheres built at 1 thread (serial path) and at 2 threads with the
 * size threshold lowered (CGAL's parallel insertion, whose cells come in
 * another order each run): the same arrays, in full and lean mode.  That
 * the parallel path ran is seen from the TBB workers it leaves. */
static void parallel_against_serial(size_t n, const double *xyz, const double *r)
{
    for (int lean = 0; lean < 2; lean++) {
        mm_alpha *s = NULL, *p = NULL;
        mm_err err;
        unsigned fl = lean ? MM_ALPHA_LEAN : 0;
        omp_set_num_threads(1);
        CHECK(mm_alpha_create_flags(n, xyz, r, fl, &s, &err) == MM_OK);
        omp_set_num_threads(2);
        CHECK(mm_alpha_create_flags(n, xyz, r, fl, &p, &err) == MM_OK);
        CHECK_MSG(thread_count() > 1, "no worker thread after the parallel build");
        if (s && p) {
            mm_alpha_view vs, vp;
            mm_alpha_get_view(s, &vs);
            mm_alpha_get_view(p, &vp);
            same_view(&vs, &vp, lean);
        }
        mm_alpha_free(s);
        mm_alpha_free(p);
    }
}

static void test_parallel_equals_serial(void)
{
    setenv("MM_ALPHA_PARALLEL_MIN", "1", 1);
    unsigned seed = 7;
    size_t n = 20000;
    double *xyz = malloc(3 * n * sizeof *xyz), *r = malloc(n * sizeof *r);
    for (size_t i = 0; xyz && r && i < n; i++) {
        for (int k = 0; k < 3; k++) {
            seed = seed * 1103515245u + 12345u;
            xyz[3 * i + k] = 60.0 * (double)(seed >> 8) / 16777216.0;
        }
        seed = seed * 1103515245u + 12345u;
        r[i] = 1.2 + 0.8 * (double)(seed >> 8) / 16777216.0;
    }
    if (xyz && r)
        parallel_against_serial(n, xyz, r);
    free(xyz);
    free(r);
    /* the cubic lattice: cospherical points everywhere, where only CGAL's
     * symbolic perturbation makes the triangulation independent of the
     * insertion order */
    static double p[3 * 8000], rr[8000];
    double c[3] = {0, 0, 0};
    size_t nl = shapes_blob(10.0, 1.0, 0.0, c, 8000, p, rr);
    parallel_against_serial(nl, p, rr);
    /* hollow shells and a blob: voids, hence listed cells in lean mode */
    static double xs[3 * 700], rs[700];
    double c1[3] = {0, 0, 0}, c2[3] = {30, 1, 2}, c3[3] = {-20, 5, 0};
    shapes_shell(200, 6, c1, xs, rs);
    shapes_shell(150, 5, c2, xs + 600, rs + 200);
    size_t nb = shapes_blob(4, 1.45, 0.01, c3, 300, xs + 1050, rs + 350);
    parallel_against_serial(350 + nb, xs, rs);
    unsetenv("MM_ALPHA_PARALLEL_MIN");
}

int main(void)
{
    RUN(test_empty_and_single);
    RUN(test_two);
    RUN(test_triangle);
    RUN(test_attached_edge);
    RUN(test_collinear);
    RUN(test_hidden);
    RUN(test_hidden_by_neighbours);
    RUN(test_exterior_vertex);
    RUN(test_random_cells);
    RUN(test_order_invariance);
    RUN(test_deterministic);
    RUN(test_degenerate_lattice);
    RUN(test_errors);
    RUN(test_lean_equals_full);
    RUN(test_parallel_equals_serial);
    return check_report();
}
