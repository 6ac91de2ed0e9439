/* core/msvol.c — molecular-surface volume and area of empty cells (see
 * core/msvol.h for the model, HACKING.md for the derivation). */
#include "core/msvol.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/ballvol.h"

#define PI 3.14159265358979323846

static const int EDGE[6][2] = {{0, 1}, {0, 2}, {0, 3},
                               {1, 2}, {1, 3}, {2, 3}};

/* What one cell adds: the probe-swept volume beyond the SA volume, the MS
 * area, and how many of its pieces are singular. */
typedef struct {
    double vol, area;
    size_t singular;
} ms_sum;

static void sub(const double *a, const double *b, double *o)
{
    for (int k = 0; k < 3; k++)
        o[k] = a[k] - b[k];
}

static double dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross(const double *a, const double *b, double *o)
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

/* The circle where spheres (ci, Ri) and (cj, Rj) meet: unit axis u from ci,
 * distance x of its centre from ci along u, radius *rho.  0 when the
 * spheres do not cross (apart, or one inside the other). */
static int circle_of(const double *ci, const double *cj, double Ri, double Rj,
                     double *u, double *x, double *rho, double *d)
{
    sub(cj, ci, u);
    *d = sqrt(dot(u, u));
    if (*d >= Ri + Rj || *d <= fabs(Ri - Rj))
        return 0;
    for (int k = 0; k < 3; k++)
        u[k] /= *d;
    *x = (*d * *d + Ri * Ri - Rj * Rj) / (2 * *d);
    *rho = sqrt(fmax(Ri * Ri - *x * *x, 0));
    return 1;
}

/* Half the angle (about the axis) of the circle of spheres i, j that lies
 * inside ball (ck, Rk): the arc is symmetric about the half-plane through
 * the axis that holds ck. */
static double half_arc_inside(const double *ci, const double *cj, double Ri,
                              double Rj, const double *ck, double Rk)
{
    double u[3], x, rho, d, w[3];
    if (!circle_of(ci, cj, Ri, Rj, u, &x, &rho, &d))
        return 0;
    for (int k = 0; k < 3; k++)
        w[k] = ck[k] - ci[k] - x * u[k];
    double zk = dot(w, u), sk = sqrt(fmax(dot(w, w) - zk * zk, 0));
    double far = zk * zk + sk * sk + rho * rho - Rk * Rk;
    if (sk * rho < 1e-12)
        return far < 0 ? PI : 0;
    double c = far / (2 * sk * rho);
    return c >= 1 ? 0 : c <= -1 ? PI : acos(c);
}

/* Per radian of arc about the axis of spheres i, j: the volume (*tv) and
 * re-entrant area (*ta) of the toroidal wedge the probe's inward normals
 * sweep under the circle (Pappus: the sector of radius p between the
 * directions to ci and cj, turned about the axis).  A sector that crosses
 * the axis (circle radius below p, a spindle torus) is clipped there: the
 * part beyond the axis lies inside the sector of the opposite side of the
 * circle when that is swept too.  Returns 1 for a spindle. */
static int torus(const double *ci, const double *cj, double Ri, double Rj,
                 double p, double *tv, double *ta)
{
    double u[3], x, rho, d;
    *tv = *ta = 0;
    if (p <= 0 || !circle_of(ci, cj, Ri, Rj, u, &x, &rho, &d))
        return 0;
    double bi = atan2(-rho, -x), bj = atan2(-rho, d - x), phi = bj - bi;
    double cdiff = -x / Ri - (d - x) / Rj; /* cos bi − cos bj */
    *tv = rho * phi * p * p / 2 + p * p * p / 3 * cdiff;
    *ta = p * (rho * phi + p * cdiff);
    if (!(rho < p && x >= 0 && x <= d))
        return 0;
    double g = acos(rho / p), q = sqrt(p * p - rho * rho);
    /* ∫ s dA and ∫ s dβ over the part beyond the axis (s < 0) */
    double below = rho * (p * p * g - rho * q) - 2.0 / 3.0 * q * q * q;
    *tv -= below;
    *ta -= p * (2 * g * rho - 2 * q);
    return 1;
}

/* The two points where the spheres c (9 doubles), r meet: o ± h·n (n the
 * unit normal of the centres' plane).  0 when they have no common point. */
static int triple_points(const double *c, const double *r, double *o,
                         double *n, double *h)
{
    double e1[3], e2[3], m[3], dd[3];
    sub(c + 3, c, e1);
    sub(c + 6, c, e2);
    cross(e1, e2, m);
    double l = sqrt(dot(m, m));
    double g11 = dot(e1, e1), g12 = dot(e1, e2), g22 = dot(e2, e2);
    double det = g11 * g22 - g12 * g12;
    if (l <= 0 || det <= 0)
        return 0;
    double b1 = 0.5 * (g11 + r[0] * r[0] - r[1] * r[1]);
    double b2 = 0.5 * (g22 + r[0] * r[0] - r[2] * r[2]);
    double al = (b1 * g22 - b2 * g12) / det, be = (b2 * g11 - b1 * g12) / det;
    for (int k = 0; k < 3; k++) {
        o[k] = c[k] + al * e1[k] + be * e2[k];
        n[k] = m[k] / l;
    }
    sub(o, c, dd);
    double w = dot(dd, dd) - r[0] * r[0];
    if (w >= 0)
        return 0;
    *h = sqrt(-w);
    return 1;
}

/* Whether the disc of radius rad about o (in the centres' plane, normal n)
 * lies inside the triangle c. */
static int disc_in_triangle(const double *c, const double *n, const double *o,
                            double rad)
{
    for (int s = 0; s < 3; s++) {
        const double *a = c + 3 * s, *b = c + 3 * ((s + 1) % 3),
                     *w = c + 3 * ((s + 2) % 3);
        double e[3], m[3], t[3], q[3];
        sub(b, a, e);
        cross(n, e, m);
        sub(w, a, t);
        sub(o, a, q);
        double lm = sqrt(dot(m, m)), side = dot(t, m) > 0 ? 1 : -1;
        if (side * dot(q, m) / lm < rad)
            return 0;
    }
    return 1;
}

/* The spherical wedge under one of the two points where the three spheres
 * of a triangle meet: the probe ball's part inside the cone from that point
 * to the three centres.  When the point is nearer than p to the centres'
 * plane, the wedge reaches through it; if the other point is swept by the
 * same cells (twin) and the cap beyond the plane lies over the triangle,
 * that cap lies inside the other side's swept space and is clipped;
 * otherwise the piece is counted as singular. */
static void vertex_wedge(const double *c, const double *r, double p, int twin,
                         ms_sum *acc)
{
    double o[3], n[3], h, x[3];
    if (p <= 0 || !triple_points(c, r, o, n, &h))
        return;
    for (int k = 0; k < 3; k++)
        x[k] = o[k] + h * n[k];
    double om = mm_ballvol_solid_angle(x, c, c + 3, c + 6);
    acc->vol += p * p * p * om / 3;
    acc->area += p * p * om;
    if (h >= p)
        return;
    if (twin && disc_in_triangle(c, n, o, sqrt(p * p - h * h))) {
        acc->vol -= PI * (p - h) * (p - h) * (2 * p + h) / 3;
        acc->area -= 2 * PI * p * (p - h);
    } else {
        acc->singular++;
    }
}

/* The area shares of the cell's four SA spheres on the empty space's
 * boundary (as in mm_ballvol_cell, sphere by sphere). */
static void sphere_shares(const double *pt, const double *r, unsigned in_v,
                          unsigned in_e, unsigned in_f, double *S)
{
    for (int m = 0; m < 4; m++) {
        S[m] = 0;
        if (in_v >> m & 1)
            S[m] = mm_ballvol_solid_angle(pt + 3 * m, pt + 3 * ((m + 1) & 3),
                                          pt + 3 * ((m + 2) & 3),
                                          pt + 3 * ((m + 3) & 3)) * r[m] * r[m];
    }
    for (int e = 0; e < 6; e++) {
        if (!(in_e >> e & 1))
            continue;
        int i = EDGE[e][0], j = EDGE[e][1], k = EDGE[5 - e][0], l = EDGE[5 - e][1];
        double d[3], ai, aj;
        sub(pt + 3 * j, pt + 3 * i, d);
        double f = mm_ballvol_dihedral(pt + 3 * i, pt + 3 * j, pt + 3 * k,
                                       pt + 3 * l) / (2 * PI);
        mm_ballvol_lens(r[i], r[j], sqrt(dot(d, d)), &ai, &aj);
        S[i] -= f * ai;
        S[j] -= f * aj;
    }
    for (int m = 0; m < 4; m++) {
        if (!(in_f >> m & 1))
            continue;
        double c[9], rr[3], a[3];
        int idx[3];
        for (int s = 0, k = 0; s < 4; s++) {
            if (s == m)
                continue;
            memcpy(c + 3 * k, pt + 3 * s, 3 * sizeof *c);
            rr[k] = r[s];
            idx[k++] = s;
        }
        mm_ballvol_triple(c, rr, a);
        for (int k = 0; k < 3; k++)
            S[idx[k]] += 0.5 * a[k];
    }
}

/* The toroidal wedges of the cell's edges in the shape: each gets the arc
 * angle of its circle in the cell's dihedral wedge, less, for each of the
 * cell's two triangles on the edge that are in the shape, the half-arc
 * inside the triangle's third ball (the exposed arcs of one region of
 * cells are exactly these sums). */
static void cell_tori(const double *pt, const double *r, double p,
                      unsigned in_e, unsigned in_f, ms_sum *acc)
{
    for (int e = 0; e < 6; e++) {
        if (!(in_e >> e & 1))
            continue;
        int i = EDGE[e][0], j = EDGE[e][1], k = EDGE[5 - e][0], l = EDGE[5 - e][1];
        const double *ci = pt + 3 * i, *cj = pt + 3 * j;
        double tv, ta;
        int spindle = torus(ci, cj, r[i], r[j], p, &tv, &ta);
        if (tv == 0 && ta == 0)
            continue;
        double th = mm_ballvol_dihedral(ci, cj, pt + 3 * k, pt + 3 * l);
        if (in_f >> l & 1) /* triangle i j k */
            th -= half_arc_inside(ci, cj, r[i], r[j], pt + 3 * k, r[k]);
        if (in_f >> k & 1) /* triangle i j l */
            th -= half_arc_inside(ci, cj, r[i], r[j], pt + 3 * l, r[l]);
        acc->vol += th * tv;
        acc->area += th * ta;
        if (spindle && fabs(th) > 1e-12)
            acc->singular++;
    }
}

/* One cell's share: conical shells under its spheres' patches (solid angle
 * Ω: Ω(R³ − a³)/3 of volume, Ω a² of contact area, a = R − p), toroidal
 * wedges, and one vertex wedge per triangle in the shape (each of its two
 * cells gets one of the two mirror-image points). */
static void cell_share(const double *pt, const double *r, double p,
                       unsigned in_v, unsigned in_e, unsigned in_f,
                       unsigned twin, ms_sum *acc)
{
    double S[4];
    sphere_shares(pt, r, in_v, in_e, in_f, S);
    for (int m = 0; m < 4; m++) {
        double R = r[m], a = fmax(R - p, 0);
        if (R <= 0)
            continue;
        acc->vol += S[m] * (R * R * R - a * a * a) / (3 * R * R);
        acc->area += S[m] * a * a / (R * R);
    }
    cell_tori(pt, r, p, in_e, in_f, acc);
    for (int m = 0; m < 4; m++) {
        if (!(in_f >> m & 1))
            continue;
        double c[9], rr[3];
        for (int s = 0, k = 0; s < 4; s++) {
            if (s == m)
                continue;
            memcpy(c + 3 * k, pt + 3 * s, 3 * sizeof *c);
            rr[k++] = r[s];
        }
        vertex_wedge(c, rr, p, twin >> m & 1, acc);
    }
}

static int cmp_size(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

static int check(const mm_alpha_view *av, const size_t *cells, size_t nc,
                 double probe, mm_err *err)
{
    if (!(probe >= 0) || !isfinite(probe))
        return mm_err_set(err, MM_EINVAL, "msvol: probe %g is not a radius", probe);
    for (size_t i = 0; i < nc; i++) {
        if (cells[i] >= av->n_cells)
            return mm_err_set(err, MM_EINVAL, "msvol: cell %zu is not a cell "
                              "of this shape", cells[i]);
        for (int m = 0; m < 4; m++)
            if (av->r[av->cells[4 * cells[i] + (size_t)m]] < probe)
                return mm_err_set(err, MM_EINVAL, "msvol: probe %g exceeds the "
                                  "radius of sphere %zu", probe,
                                  av->cells[4 * cells[i] + (size_t)m]);
    }
    return MM_OK;
}

/* Bit m set when the cell across facet m of cell c is in the sorted set. */
static unsigned twins(const mm_alpha_view *av, size_t c, const size_t *sorted,
                      size_t nc)
{
    unsigned t = 0;
    for (int m = 0; m < 4; m++) {
        size_t nb = av->cell_neighbors[4 * c + (size_t)m];
        if (nb < av->n_cells && bsearch(&nb, sorted, nc, sizeof nb, cmp_size))
            t |= 1u << m;
    }
    return t;
}

int mm_msvol_cells(const mm_alpha *a, const size_t *cells, size_t nc,
                   double probe, double *volume, double *area,
                   size_t *n_singular, mm_err *err)
{
    mm_alpha_view av;
    mm_alpha_get_view(a, &av);
    int rc = check(&av, cells, nc, probe, err);
    if (rc)
        return rc;
    size_t *sorted = mm_alloc_array(nc ? nc : 1, sizeof *sorted);
    if (!sorted)
        return mm_err_set(err, MM_ENOMEM, "msvol: out of memory");
    memcpy(sorted, cells, nc * sizeof *sorted);
    qsort(sorted, nc, sizeof *sorted, cmp_size);
    ms_sum acc = {0, 0, 0};
    double sa_vol = 0;
    for (size_t i = 0; i < nc; i++) {
        const size_t *cv = av.cells + 4 * cells[i];
        double pt[12], r[4], e, s;
        unsigned in_v = 0, in_f = 0;
        for (int m = 0; m < 4; m++) {
            memcpy(pt + 3 * m, av.xyz + 3 * cv[m], 3 * sizeof *pt);
            r[m] = av.r[cv[m]];
            if (av.status[cv[m]] == MM_ALPHA_VERTEX)
                in_v |= 1u << m;
            if (av.facet_in_shape[4 * cells[i] + (size_t)m])
                in_f |= 1u << m;
        }
        unsigned in_e = av.cell_edge_in[cells[i]];
        mm_ballvol_cell(pt, r, in_v, in_e, in_f, &e, &s);
        sa_vol += e;
        cell_share(pt, r, probe, in_v, in_e, in_f,
                   twins(&av, cells[i], sorted, nc), &acc);
    }
    free(sorted);
    /* the shares cancel to the last few ulps, as the SA ones do */
    *volume = sa_vol + acc.vol > 0 ? sa_vol + acc.vol : 0;
    *area = acc.area > 0 ? acc.area : 0;
    if (n_singular)
        *n_singular = acc.singular;
    return MM_OK;
}
