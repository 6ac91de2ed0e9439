/* core/ballvol.c — intersections of balls and the empty part of a cell (see
 * core/ballvol.h). */
#include "core/ballvol.h"

#include <math.h>

#define PI 3.14159265358979323846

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

static double norm(const double *a)
{
    return sqrt(dot(a, a));
}

static double ball_volume(double r)
{
    return 4.0 / 3.0 * PI * r * r * r;
}

double mm_ballvol_lens(double r1, double r2, double d, double *a1,
                       double *a2)
{
    double s1 = 0, s2 = 0, v = 0;
    if (d >= r1 + r2) {
        v = 0;
    } else if (d <= fabs(r1 - r2)) {
        /* the smaller ball lies inside the larger one */
        double rs = r1 < r2 ? r1 : r2;
        v = ball_volume(rs);
        if (r1 < r2)
            s1 = 4 * PI * rs * rs;
        else
            s2 = 4 * PI * rs * rs;
    } else {
        /* two caps cut off by the radical plane, x1 from centre 1 */
        double x1 = (d * d + r1 * r1 - r2 * r2) / (2 * d);
        double h1 = r1 - x1, h2 = r2 - (d - x1);
        v = PI * h1 * h1 * (3 * r1 - h1) / 3 + PI * h2 * h2 * (3 * r2 - h2) / 3;
        s1 = 2 * PI * r1 * h1;
        s2 = 2 * PI * r2 * h2;
    }
    if (a1)
        *a1 = s1;
    if (a2)
        *a2 = s2;
    return v;
}

/* The counter-clockwise angle about axis a (unit) from x to y, both on the
 * circle of axis a and height cb, in [0, 2π). */
static double arc_angle(const double *a, double cb, const double *x,
                        const double *y)
{
    double v0[3], v1[3], w[3];
    for (int k = 0; k < 3; k++) {
        v0[k] = x[k] - cb * a[k];
        v1[k] = y[k] - cb * a[k];
    }
    cross(v0, v1, w);
    double t = atan2(dot(w, a), dot(v0, v1));
    return t < 0 ? t + 2 * PI : t;
}

/* The signed turning angle at corner x (unit) of a region on the unit
 * sphere, from the arc about a_in to the arc about a_out. */
static double turn(const double *a_in, const double *a_out, const double *x)
{
    double ti[3], to[3], w[3];
    cross(a_in, x, ti);
    cross(a_out, x, to);
    cross(ti, to, w);
    return atan2(dot(w, x), dot(ti, to));
}

/* The patch of the unit sphere inside two caps (axes at, au; cosines of
 * their angular radii ct, cu) whose circles cross at p and q: its solid
 * angle, returned, and the integral of the unit normal over it (*m).  Its
 * boundary runs counter-clockwise about at along the first cap's circle
 * and about au along the second's; Gauss–Bonnet gives the angle and
 * ∫ n dΩ = ½ ∮ u × du the vector. */
static double lune(const double *at, double ct, const double *au, double cu,
                   const double *p, const double *q, double *m)
{
    double w[3], x[3], y[3], d[3], c1[3], c2[3];
    cross(at, p, w);
    const double *xs = dot(w, au) > 0 ? p : q, *ys = xs == p ? q : p;
    for (int k = 0; k < 3; k++) {
        x[k] = xs[k];
        y[k] = ys[k];
    }
    double tt = arc_angle(at, ct, x, y), tu = arc_angle(au, cu, y, x);
    sub(y, x, d);
    cross(at, d, c1);
    sub(x, y, d);
    cross(au, d, c2);
    for (int k = 0; k < 3; k++)
        m[k] = 0.5 * (ct * c1[k] + (1 - ct * ct) * tt * at[k] + cu * c2[k] +
                      (1 - cu * cu) * tu * au[k]);
    return 2 * PI - ct * tt - cu * tu - turn(at, au, y) - turn(au, at, x);
}

/* The generic case: the three spheres meet at P and Q = o ± h·n. */
static double triple_generic(const double *c, const double *r,
                             const double *o, const double *n, double h,
                             double *a)
{
    double vol = 0;
    for (int s = 0; s < 3; s++) {
        int t = (s + 1) % 3, u = (s + 2) % 3;
        const double *cs = c + 3 * s;
        double ax[2][3], cb[2], p[3], q[3], m[3], dc[3];
        for (int j = 0; j < 2; j++) {
            int o2 = j ? u : t;
            sub(c + 3 * o2, cs, ax[j]);
            double dd = norm(ax[j]);
            for (int k = 0; k < 3; k++)
                ax[j][k] /= dd;
            cb[j] = (dd * dd + r[s] * r[s] - r[o2] * r[o2]) / (2 * dd * r[s]);
        }
        for (int k = 0; k < 3; k++) {
            p[k] = (o[k] + h * n[k] - cs[k]) / r[s];
            q[k] = (o[k] - h * n[k] - cs[k]) / r[s];
        }
        double omega = lune(ax[0], cb[0], ax[1], cb[1], p, q, m);
        double area = r[s] * r[s] * omega;
        sub(cs, o, dc);
        vol += r[s] * area + r[s] * r[s] * dot(dc, m);
        if (a)
            a[s] = area;
    }
    return vol / 3;
}

/* The point of the centres' plane with equal power to the three spheres,
 * the plane's unit normal, and that power. */
static double power_centre(const double *c, const double *r, double *o,
                           double *n)
{
    double e1[3], e2[3], m[3];
    sub(c + 3, c, e1);
    sub(c + 6, c, e2);
    cross(e1, e2, m);
    double mm = dot(m, m), l = sqrt(mm);
    /* o − c0 = α e1 + β e2 with 2(o − c0)·e_i = |e_i|² + r0² − r_i² */
    double b1 = 0.5 * (dot(e1, e1) + r[0] * r[0] - r[1] * r[1]);
    double b2 = 0.5 * (dot(e2, e2) + r[0] * r[0] - r[2] * r[2]);
    double g11 = dot(e1, e1), g12 = dot(e1, e2), g22 = dot(e2, e2);
    double det = g11 * g22 - g12 * g12;
    double al = (b1 * g22 - b2 * g12) / det, be = (b2 * g11 - b1 * g12) / det;
    for (int k = 0; k < 3; k++) {
        o[k] = c[k] + al * e1[k] + be * e2[k];
        n[k] = m[k] / l;
    }
    double d[3];
    sub(o, c, d);
    return dot(d, d) - r[0] * r[0];
}

/* No common point of the three spheres: the intersection is empty, the
 * lens of two inside the third, or the "coin" of one ball cut by two. */
static double triple_special(const double *c, const double *r,
                             const double *n, double *a)
{
    int inside[3], count = 0;
    for (int u = 0; u < 3; u++) {
        int s = (u + 1) % 3, t = (u + 2) % 3;
        double ax[3], side[3], pt[3], dd;
        sub(c + 3 * t, c + 3 * s, ax);
        dd = norm(ax);
        double x = (dd * dd + r[s] * r[s] - r[t] * r[t]) / (2 * dd);
        double rho = sqrt(fmax(r[s] * r[s] - x * x, 0));
        cross(n, ax, side);
        double ls = norm(side);
        for (int k = 0; k < 3; k++)
            pt[k] = c[3 * s + k] + x * ax[k] / dd + rho * side[k] / ls -
                    c[3 * u + k];
        inside[u] = dot(pt, pt) < r[u] * r[u];
        count += inside[u];
    }
    double area[3] = {0, 0, 0}, vol = 0;
    for (int u = 0; u < 3 && count == 1; u++) {
        int s = (u + 1) % 3, t = (u + 2) % 3;
        double d[3];
        sub(c + 3 * s, c + 3 * t, d);
        if (inside[u])
            vol = mm_ballvol_lens(r[s], r[t], norm(d), &area[s], &area[t]);
    }
    for (int s = 0; s < 3 && count >= 2; s++) {
        int t = (s + 1) % 3, u = (s + 2) % 3;
        if (!inside[t] || !inside[u])
            continue;
        /* circles S_s∩S_u inside B_t and S_s∩S_t inside B_u: B_s less its
         * two disjoint outer parts */
        double d1[3], d2[3], at, au, bt, bu;
        sub(c + 3 * t, c + 3 * s, d1);
        sub(c + 3 * u, c + 3 * s, d2);
        vol = mm_ballvol_lens(r[s], r[t], norm(d1), &at, &bt) +
              mm_ballvol_lens(r[s], r[u], norm(d2), &au, &bu) -
              ball_volume(r[s]);
        area[s] = at + au - 4 * PI * r[s] * r[s];
        area[t] = bt;
        area[u] = bu;
        break;
    }
    if (a)
        for (int s = 0; s < 3; s++)
            a[s] = area[s];
    return vol;
}

double mm_ballvol_triple(const double *c, const double *r, double *a)
{
    double d[3][3];
    for (int s = 0; s < 3; s++) {
        double e[3];
        sub(c + 3 * ((s + 1) % 3), c + 3 * s, e);
        d[s][0] = norm(e); /* between s and s+1 */
    }
    for (int s = 0; s < 3; s++) {
        int t = (s + 1) % 3, u = (s + 2) % 3;
        double dst = d[s][0];
        if (dst >= r[s] + r[t]) {
            if (a)
                a[0] = a[1] = a[2] = 0;
            return 0;
        }
        if (dst <= r[s] - r[t] || dst <= r[t] - r[s]) {
            /* one ball of the pair inside the other: the inner one and the
             * third */
            int in = r[s] < r[t] ? s : t, out = in == s ? t : s;
            double e[3], ai, au;
            sub(c + 3 * u, c + 3 * in, e);
            double v = mm_ballvol_lens(r[in], r[u], norm(e), &ai, &au);
            if (a) {
                a[out] = 0;
                a[in] = ai;
                a[u] = au;
            }
            return v;
        }
    }
    double o[3], n[3];
    double w = power_centre(c, r, o, n);
    if (w < 0)
        return triple_generic(c, r, o, n, sqrt(-w), a);
    return triple_special(c, r, n, a);
}

/* The solid angle at corner p0 of tetrahedron p0 p1 p2 p3 (Van Oosterom &
 * Strackee). */
double mm_ballvol_solid_angle(const double *p0, const double *p1,
                              const double *p2, const double *p3)
{
    double a[3], b[3], c[3], bc[3];
    sub(p1, p0, a);
    sub(p2, p0, b);
    sub(p3, p0, c);
    cross(b, c, bc);
    double la = norm(a), lb = norm(b), lc = norm(c);
    double num = fabs(dot(a, bc));
    double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb +
                 dot(b, c) * la;
    double t = 2 * atan2(num, den);
    return t < 0 ? t + 4 * PI : t;
}

/* The dihedral angle of a tetrahedron at edge p-q, whose other corners
 * are s and t. */
double mm_ballvol_dihedral(const double *p, const double *q, const double *s,
                           const double *t)
{
    double e[3], u[3], v[3], n1[3], n2[3], w[3];
    sub(q, p, e);
    sub(s, p, u);
    sub(t, p, v);
    cross(e, u, n1);
    cross(e, v, n2);
    cross(n1, n2, w);
    return atan2(norm(w), dot(n1, n2));
}

static const int EDGE[6][2] = {{0, 1}, {0, 2}, {0, 3},
                               {1, 2}, {1, 3}, {2, 3}};

void mm_ballvol_cell(const double *p, const double *r, unsigned in_v,
                     unsigned in_e, unsigned in_f, double *empty,
                     double *area)
{
    double e1[3], e2[3], e3[3], x[3];
    sub(p + 3, p, e1);
    sub(p + 6, p, e2);
    sub(p + 9, p, e3);
    cross(e2, e3, x);
    double vol = fabs(dot(e1, x)) / 6, surf = 0;
    for (int m = 0; m < 4; m++) {
        if (!(in_v >> m & 1))
            continue;
        double f = mm_ballvol_solid_angle(p + 3 * m, p + 3 * ((m + 1) & 3),
                               p + 3 * ((m + 2) & 3),
                               p + 3 * ((m + 3) & 3)) / (4 * PI);
        vol -= f * ball_volume(r[m]);
        surf += f * 4 * PI * r[m] * r[m];
    }
    for (int e = 0; e < 6; e++) {
        if (!(in_e >> e & 1))
            continue;
        int i = EDGE[e][0], j = EDGE[e][1], k = EDGE[5 - e][0],
            l = EDGE[5 - e][1];
        double d[3], ai, aj;
        sub(p + 3 * j, p + 3 * i, d);
        double f = mm_ballvol_dihedral(p + 3 * i, p + 3 * j, p + 3 * k, p + 3 * l) /
                   (2 * PI);
        vol += f * mm_ballvol_lens(r[i], r[j], norm(d), &ai, &aj);
        surf -= f * (ai + aj);
    }
    for (int m = 0; m < 4; m++) {
        if (!(in_f >> m & 1))
            continue;
        double c[9], rr[3], a[3];
        for (int s = 0, k = 0; s < 4; s++) {
            if (s == m)
                continue;
            for (int q = 0; q < 3; q++)
                c[3 * k + q] = p[3 * s + q];
            rr[k++] = r[s];
        }
        vol -= 0.5 * mm_ballvol_triple(c, rr, a);
        surf += 0.5 * (a[0] + a[1] + a[2]);
    }
    *empty = vol;
    *area = surf;
}
