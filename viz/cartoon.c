/* viz/cartoon.c — secondary structure from the Cα trace and the ribbon mesh;
 * see viz/cartoon.h. */
#include "viz/cartoon.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

/* α-helix and β-strand Cα distances to residues i+2, i+3, i+4 and their
 * tolerances (P-SEA's table, Labesse et al. 1997). */
static const double kHelixD[3] = {5.5, 5.3, 6.4}, kHelixTol[3] = {0.5, 0.5, 0.6};
static const double kStrandD[3] = {6.7, 9.9, 12.4}, kStrandTol[3] = {0.6, 0.9, 1.1};
/* Cα-Cα distance of residues on neighbouring strands of a sheet (4.4-5.5 Å
 * in parallel and antiparallel sheets). */
static const double kPartner = 5.5;
enum { MIN_HELIX = 4, MIN_STRAND = 3 };

void mm_cartoon_opts_default(mm_cartoon_opts *o)
{
    o->samples = 6;
    o->sides = 12;
    o->coil_radius = 0.3;
    o->helix_width = 2.6;
    o->helix_thickness = 0.5;
    o->strand_width = 2.0;
    o->strand_thickness = 0.5;
}

static double dist(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/* 1 when residues i..i+4 are one unbroken protein segment whose i+2..i+4
 * distances match the table d within tol. */
static int matches(size_t n, const mm_cartoon_residue *res, size_t i, const double *d,
                   const double *tol)
{
    if (i + 4 >= n)
        return 0;
    for (size_t k = i; k <= i + 4; k++)
        if (res[k].nucleic || (k > i && res[k].breaks))
            return 0;
    for (int k = 0; k < 3; k++)
        if (fabs(dist(res[i].ca, res[i + 2 + k].ca) - d[k]) > tol[k])
            return 0;
    return 1;
}

/* Turns runs of `what` shorter than min into coil. */
static void drop_short(size_t n, const mm_cartoon_residue *res, char *ss, char what, size_t min)
{
    for (size_t i = 0, j; i < n; i = j) {
        for (j = i + 1; j < n && ss[j] == ss[i] && !res[j].breaks; j++)
            ;
        if (ss[i] == what && j - i < min)
            memset(ss + i, MM_CARTOON_COIL, j - i);
    }
}

void mm_cartoon_assign(size_t n, const mm_cartoon_residue *res, char *ss)
{
    memset(ss, MM_CARTOON_COIL, n);
    for (size_t i = 0; i < n; i++) {
        if (matches(n, res, i, kStrandD, kStrandTol))
            memset(ss + i, MM_CARTOON_STRAND, 5);
    }
    /* A strand residue needs a sheet partner; test against the candidates
     * before any is cleared, so the relation stays symmetric. */
    char *cand = malloc(n ? n : 1);
    if (cand)
        memcpy(cand, ss, n);
    for (size_t i = 0; i < n && cand; i++) {
        int partner = 0;
        for (size_t j = 0; j < n && cand[i] == MM_CARTOON_STRAND && !partner; j++)
            partner = cand[j] == MM_CARTOON_STRAND && (i > j ? i - j : j - i) >= 3 &&
                      dist(res[i].ca, res[j].ca) <= kPartner;
        if (!partner)
            ss[i] = MM_CARTOON_COIL;
    }
    free(cand);
    for (size_t i = 0; i < n; i++) {
        if (matches(n, res, i, kHelixD, kHelixTol))
            memset(ss + i, MM_CARTOON_HELIX, 5);
    }
    drop_short(n, res, ss, MM_CARTOON_HELIX, MIN_HELIX);
    drop_short(n, res, ss, MM_CARTOON_STRAND, MIN_STRAND);
}

/* ---------------------------------------------------------------- mesh */

typedef struct ring {
    double c[3], t[3], d[3];   /* centre, tangent, width direction */
    double a, b;               /* half width, half thickness */
    unsigned char rgb[3];
} ring;

typedef struct builder {
    const mm_cartoon_opts *o;
    ring *rings;
    size_t n, cap;
    size_t *starts;            /* first ring of each segment; -1 ends */
    size_t nseg, segcap;
} builder;

static int push_ring(builder *b, const ring *r)
{
    if (b->n == b->cap) {
        size_t cap = b->cap ? 2 * b->cap : 256;
        ring *nr = mm_realloc_array(b->rings, cap, sizeof *nr);
        if (!nr)
            return MM_ENOMEM;
        b->rings = nr;
        b->cap = cap;
    }
    b->rings[b->n++] = *r;
    return MM_OK;
}

static int push_segment(builder *b)
{
    if (b->nseg + 1 >= b->segcap) {
        size_t cap = b->segcap ? 2 * b->segcap : 16;
        size_t *ns = mm_realloc_array(b->starts, cap, sizeof *ns);
        if (!ns)
            return MM_ENOMEM;
        b->starts = ns;
        b->segcap = cap;
    }
    b->starts[b->nseg++] = b->n;
    return MM_OK;
}

static void half_size(const mm_cartoon_opts *o, char ss, double *a, double *b)
{
    if (ss == MM_CARTOON_HELIX) {
        *a = o->helix_width / 2;
        *b = o->helix_thickness / 2;
    } else if (ss == MM_CARTOON_STRAND) {
        *a = o->strand_width / 2;
        *b = o->strand_thickness / 2;
    } else {
        *a = *b = o->coil_radius;
    }
}

/* Control points of segment [s, e): Cα, with strand interiors smoothed
 * (a strand's Cα zigzag by ±1 Å about its axis), and width directions: Cα
 * to O, or away from the neighbours' midpoint without O, each flipped to
 * agree with the previous one so the ribbon does not twist by half turns. */
static void controls(const mm_cartoon_residue *res, const char *ss, size_t s, size_t e,
                     double *p, double *d)
{
    for (size_t i = s; i < e; i++) {
        double *pi = p + 3 * (i - s), *di = d + 3 * (i - s);
        size_t lo = i > s ? i - 1 : i, hi = i + 1 < e ? i + 1 : i;
        int smooth = ss[i] == MM_CARTOON_STRAND && ss[lo] == MM_CARTOON_STRAND &&
                     ss[hi] == MM_CARTOON_STRAND && lo != i && hi != i;
        for (int k = 0; k < 3; k++) {
            double mid = (res[lo].ca[k] + res[hi].ca[k]) / 2;
            pi[k] = smooth ? (res[i].ca[k] + mid) / 2 : res[i].ca[k];
            di[k] = res[i].has_o ? res[i].o[k] - res[i].ca[k] : res[i].ca[k] - mid;
        }
        if (i > s && di[0] * di[-3] + di[1] * di[-2] + di[2] * di[-1] < 0)
            for (int k = 0; k < 3; k++)
                di[k] = -di[k];
    }
}

/* Catmull-Rom point and tangent between p1 and p2 at t. */
static void spline(const double *p0, const double *p1, const double *p2, const double *p3,
                   double t, double *c, double *tan)
{
    double t2 = t * t, t3 = t2 * t;
    for (int k = 0; k < 3; k++) {
        c[k] = 0.5 * (2 * p1[k] + (-p0[k] + p2[k]) * t + (2 * p0[k] - 5 * p1[k] + 4 * p2[k] - p3[k]) * t2 +
                      (-p0[k] + 3 * p1[k] - 3 * p2[k] + p3[k]) * t3);
        tan[k] = 0.5 * ((-p0[k] + p2[k]) + 2 * (2 * p0[k] - 5 * p1[k] + 4 * p2[k] - p3[k]) * t +
                        3 * (-p0[k] + 3 * p1[k] - 3 * p2[k] + p3[k]) * t2);
    }
}

static double smoothstep(double t)
{
    return t * t * (3 - 2 * t);
}

/* The rings of interval i -> i+1 of a segment of m control points (the
 * last interval also gets its end ring).  A strand's last residue starts
 * the arrow head: a ring of the strand's width, then one of the head's. */
static int interval_rings(builder *b, const mm_cartoon_residue *res, const char *ss,
                          size_t s, size_t m, size_t i, const double *p, const double *d)
{
    const mm_cartoon_opts *o = b->o;
    size_t g = s + i;
    int arrow = ss[g] == MM_CARTOON_STRAND && ss[g + 1] != MM_CARTOON_STRAND;
    const double *p0 = p + 3 * (i ? i - 1 : 0), *p1 = p + 3 * i, *p2 = p + 3 * (i + 1),
                 *p3 = p + 3 * (i + 2 < m ? i + 2 : m - 1);
    double a0, b0, a1, b1;
    half_size(o, ss[g], &a0, &b0);
    half_size(o, ss[g + 1], &a1, &b1);
    int steps = o->samples + (i + 2 == m);
    for (int k = -arrow; k < steps; k++) {
        double t = k < 0 ? 0 : (double)k / o->samples, w = arrow ? t : smoothstep(t);
        ring r;
        spline(p0, p1, p2, p3, t, r.c, r.t);
        for (int q = 0; q < 3; q++)
            r.d[q] = d[3 * i + q] * (1 - t) + d[3 * (i + 1) + q] * t;
        double ah = arrow && k >= 0 ? 0.8 * o->strand_width : a0;
        r.a = ah * (1 - w) + a1 * w;
        r.b = b0 * (1 - w) + b1 * w;
        memcpy(r.rgb, res[t < 0.5 ? g : g + 1].rgb, 3);
        if (push_ring(b, &r))
            return MM_ENOMEM;
    }
    return MM_OK;
}

static int segment_rings(builder *b, const mm_cartoon_residue *res, const char *ss, size_t s,
                         size_t e)
{
    size_t m = e - s;
    double *p = mm_alloc_array(m, 3 * sizeof *p), *d = mm_alloc_array(m, 3 * sizeof *d);
    int rc = p && d ? push_segment(b) : MM_ENOMEM;
    if (!rc)
        controls(res, ss, s, e, p, d);
    for (size_t i = 0; i + 1 < m && !rc; i++)
        rc = interval_rings(b, res, ss, s, m, i, p, d);
    free(p);
    free(d);
    return rc;
}

static void unit(double *v)
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (n > 0)
        for (int k = 0; k < 3; k++)
            v[k] /= n;
}

static void cross(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* The section frame of a ring: width direction w made orthogonal to the
 * tangent, thickness direction n = t x w. */
static void ring_frame(const ring *r, double *w, double *n)
{
    double t[3] = {r->t[0], r->t[1], r->t[2]};
    unit(t);
    double dt = r->d[0] * t[0] + r->d[1] * t[1] + r->d[2] * t[2];
    for (int k = 0; k < 3; k++)
        w[k] = r->d[k] - dt * t[k];
    if (w[0] * w[0] + w[1] * w[1] + w[2] * w[2] < 1e-12) {
        double any[3] = {fabs(t[0]) < 0.9, fabs(t[0]) >= 0.9, 0};
        cross(t, any, w);
    }
    unit(w);
    cross(t, w, n);
    unit(n);
}

static void emit_ring(const builder *b, const ring *r, mm_cartoon_mesh *m)
{
    double w[3], n[3];
    int sides = b->o->sides;
    ring_frame(r, w, n);
    for (int k = 0; k < sides; k++) {
        double th = 2 * M_PI * k / sides, c = cos(th), s = sin(th);
        double *x = m->xyz + 3 * m->np, *nv = m->normal + 3 * m->np;
        for (int q = 0; q < 3; q++) {
            x[q] = r->c[q] + r->a * c * w[q] + r->b * s * n[q];
            nv[q] = r->b * c * w[q] + r->a * s * n[q];
        }
        unit(nv);
        memcpy(m->rgb + 3 * m->np, r->rgb, 3);
        m->np++;
    }
}

static void emit_quads(const builder *b, size_t first, size_t last, mm_cartoon_mesh *m)
{
    size_t sides = (size_t)b->o->sides;
    for (size_t r = first; r + 1 < last; r++) {
        for (size_t k = 0; k < sides; k++) {
            size_t a = r * sides + k, c = r * sides + (k + 1) % sides;
            size_t *t = m->tris + 3 * m->nt;
            t[0] = a, t[1] = c, t[2] = a + sides;
            t[3] = c, t[4] = c + sides, t[5] = a + sides;
            m->nt += 2;
        }
    }
}

static int emit_mesh(const builder *b, mm_cartoon_mesh *out)
{
    mm_cartoon_mesh m = {0};
    size_t sides = (size_t)b->o->sides, np = b->n * sides;
    m.xyz = mm_alloc_array(np + 1, 3 * sizeof *m.xyz);
    m.normal = mm_alloc_array(np + 1, 3 * sizeof *m.normal);
    m.rgb = mm_alloc_array(np + 1, 3);
    m.tris = mm_alloc_array(2 * np + 1, 3 * sizeof *m.tris);
    if (!m.xyz || !m.normal || !m.rgb || !m.tris) {
        mm_cartoon_mesh_free(&m);
        return MM_ENOMEM;
    }
    for (size_t i = 0; i < b->n; i++)
        emit_ring(b, &b->rings[i], &m);
    for (size_t s = 0; s < b->nseg; s++)
        emit_quads(b, b->starts[s], s + 1 < b->nseg ? b->starts[s + 1] : b->n, &m);
    *out = m;
    return MM_OK;
}

int mm_cartoon_build(size_t n, const mm_cartoon_residue *res, const char *ss,
                     const mm_cartoon_opts *opts, mm_cartoon_mesh *mesh, mm_err *err)
{
    mm_cartoon_opts o;
    mm_cartoon_opts_default(&o);
    if (opts)
        o = *opts;
    if (o.samples < 1 || o.sides < 3)
        return mm_err_set(err, MM_EINVAL, "cartoon: samples >= 1 and sides >= 3");
    char *own = ss ? NULL : malloc(n ? n : 1);
    if (!ss && !own)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    if (own)
        mm_cartoon_assign(n, res, own);
    const char *use = ss ? ss : own;
    builder b = {&o, NULL, 0, 0, NULL, 0, 0};
    int rc = MM_OK;
    for (size_t s = 0, e; s < n && !rc; s = e) {
        for (e = s + 1; e < n && !res[e].breaks && res[e].nucleic == res[s].nucleic; e++)
            ;
        if (e - s >= 2)
            rc = segment_rings(&b, res, use, s, e);
    }
    if (!rc)
        rc = emit_mesh(&b, mesh);
    free(b.rings);
    free(b.starts);
    free(own);
    return rc ? mm_err_set(err, rc, "out of memory") : MM_OK;
}

void mm_cartoon_mesh_free(mm_cartoon_mesh *m)
{
    if (!m)
        return;
    free(m->xyz);
    free(m->normal);
    free(m->rgb);
    free(m->tris);
    memset(m, 0, sizeof *m);
}
