#include "core/interp.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

#define NOGROUP ((size_t)-1)
#define RAD (3.14159265358979323846 / 180.0)

static const char *const method_names[] = {"residue", "corkscrew", "linear"};
static const char *const rate_names[] = {"linear", "ramp", "sinusoidal"};

int mm_interp_method_parse(const char *s)
{
    for (int k = 0; k < 3; k++)
        if (s && !strcmp(s, method_names[k]))
            return k;
    return -1;
}

int mm_interp_rate_parse(const char *s)
{
    for (int k = 0; k < 3; k++)
        if (s && !strcmp(s, rate_names[k]))
            return k;
    return -1;
}

const char *mm_interp_method_name(int method)
{
    return method >= 0 && method < 3 ? method_names[method] : "?";
}

const char *mm_interp_rate_name(int rate)
{
    return rate >= 0 && rate < 3 ? rate_names[rate] : "?";
}

double mm_interp_rate_apply(int rate, double f)
{
    const double pi = 3.14159265358979323846;
    if (f <= 0 || f >= 1)
        return f <= 0 ? 0.0 : 1.0;
    if (rate == MM_RATE_RAMP)
        return 1.0 - cos(0.5 * pi * f);
    if (rate == MM_RATE_SINUSOIDAL)
        return 0.5 * (1.0 - cos(pi * f));
    return f;
}

/* A screw motion: angle (radians) about unit axis through point, plus
 * shift along the axis. */
typedef struct screw {
    double angle, axis[3], point[3], shift;
} screw;

struct mm_interp {
    int method;
    size_t n, nd;
    double *a, *b;
    int *d0, *d1;        /* per particle: the domains blended (-1: straight line) */
    double *w;           /* weight of d1 */
    mm_xform *full;      /* per domain: A onto B */
    screw *rel;          /* per domain: relative to the fixed domain */
    double *lo, *hi;     /* per domain: the part of [0, 1] its relative motion takes */
    screw fixed;         /* the fixed domain's own motion */
};

void mm_interp_free(mm_interp *ip)
{
    if (!ip)
        return;
    free(ip->a);
    free(ip->b);
    free(ip->d0);
    free(ip->d1);
    free(ip->w);
    free(ip->full);
    free(ip->rel);
    free(ip->lo);
    free(ip->hi);
    free(ip);
}

/* The rigid transform of s times the screw. */
static void screw_xform(const screw *sc, double s, mm_xform *out)
{
    double th = s * sc->angle, c = cos(th), si = sin(th), C = 1 - c;
    const double *u = sc->axis, *p = sc->point;
    double R[9] = {c + u[0] * u[0] * C,        u[0] * u[1] * C - u[2] * si, u[0] * u[2] * C + u[1] * si,
                   u[1] * u[0] * C + u[2] * si, c + u[1] * u[1] * C,        u[1] * u[2] * C - u[0] * si,
                   u[2] * u[0] * C - u[1] * si, u[2] * u[1] * C + u[0] * si, c + u[2] * u[2] * C};
    mm_xform_identity(out);
    memcpy(out->R, R, sizeof R);
    for (int r = 0; r < 3; r++)
        out->t[r] = p[r] - (R[3 * r] * p[0] + R[3 * r + 1] * p[1] + R[3 * r + 2] * p[2]) +
                    s * sc->shift * u[r];
}

static void to_screw(const mm_xform *xf, const double near[3], screw *sc)
{
    mm_domains_screw(xf, near, &sc->angle, sc->axis, sc->point, &sc->shift);
    sc->angle *= RAD;
}

static void xform_inverse(const mm_xform *xf, mm_xform *inv)
{
    mm_xform_identity(inv);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            inv->R[3 * r + c] = xf->R[3 * c + r];
    for (int r = 0; r < 3; r++)
        inv->t[r] = -(inv->R[3 * r] * xf->t[0] + inv->R[3 * r + 1] * xf->t[1] +
                      inv->R[3 * r + 2] * xf->t[2]);
}

/* Each hinge run blends the domains before and after it, its residues
 * weighted by their place along the run; other residues follow their
 * domain. */
static void residue_weights(const mm_domains_result *dom, int *r0, int *r1, double *rw)
{
    size_t n = dom->nres;
    for (size_t r = 0; r < n; r++) {
        r0[r] = r1[r] = dom->label[r];
        rw[r] = 0;
    }
    for (size_t lo = 0; lo < n;) {
        if (!dom->hinge[lo]) {
            lo++;
            continue;
        }
        size_t hi = lo;
        while (hi + 1 < n && dom->hinge[hi + 1])
            hi++;
        int dl = dom->label[lo > 0 ? lo - 1 : lo], dr = dom->label[hi + 1 < n ? hi + 1 : hi];
        for (size_t q = lo; q <= hi; q++) {
            r0[q] = dl;
            r1[q] = dr;
            rw[q] = (double)(q - lo + 1) / (double)(hi - lo + 2);
        }
        lo = hi + 1;
    }
}

/* Each domain's fit on all its particles, and its screw against the
 * fixed domain. */
static int domain_motions(mm_interp *ip, const mm_domains_result *dom)
{
    size_t n = ip->n, nd = dom->ndomains;
    double *pa = mm_alloc_array(n + 1, 3 * sizeof *pa), *pb = mm_alloc_array(n + 1, 3 * sizeof *pb);
    double *cen = mm_calloc_array(nd, 3 * sizeof *cen);
    int rc = pa && pb && cen ? 0 : -1;
    for (size_t j = 0; !rc && j < nd; j++) {
        size_t m = 0;
        for (size_t k = 0; k < n; k++)
            if (dom->res_of[k] != NOGROUP && dom->label[dom->res_of[k]] == (int)j) {
                memcpy(pa + 3 * m, ip->a + 3 * k, 3 * sizeof *pa);
                memcpy(pb + 3 * m, ip->b + 3 * k, 3 * sizeof *pb);
                for (int d = 0; d < 3; d++)
                    cen[3 * j + d] += ip->a[3 * k + d];
                m++;
            }
        for (int d = 0; m && d < 3; d++)
            cen[3 * j + d] /= (double)m;
        mm_align_result fit;
        mm_xform_identity(&ip->full[j]);
        if (m >= 3 && mm_align_fit(m, pa, pb, NULL, 0, &fit, NULL) == MM_OK)
            ip->full[j] = fit.xf;
    }
    if (!rc) {
        mm_xform inv, rel;
        xform_inverse(&ip->full[dom->fixed], &inv);
        to_screw(&ip->full[dom->fixed], cen + 3 * dom->fixed, &ip->fixed);
        for (size_t j = 0; j < nd; j++) {
            mm_xform_compose(&inv, &ip->full[j], &rel);
            to_screw(&rel, cen + 3 * j, &ip->rel[j]);
        }
    }
    free(pa);
    free(pb);
    free(cen);
    return rc;
}

/* Staggered schedule: the moving domains in order of rotation angle,
 * largest first, rank i of m starting at stagger·i/(m − 1) and taking
 * 1 − stagger of the time; the fixed domain takes it all. */
static void schedule(mm_interp *ip, const mm_domains_result *dom, double stagger)
{
    size_t m = dom->ndomains > 1 ? dom->ndomains - 1 : 1;
    for (size_t j = 0; j < dom->ndomains; j++) {
        size_t rank = 0;
        for (size_t i = 0; i < dom->ndomains; i++)
            if (i != dom->fixed && i != j && (ip->rel[i].angle > ip->rel[j].angle ||
                                              (ip->rel[i].angle == ip->rel[j].angle && i < j)))
                rank++;
        int moving = j != dom->fixed && m > 1;
        ip->lo[j] = moving ? stagger * (double)rank / (double)(m - 1) : 0.0;
        ip->hi[j] = moving ? ip->lo[j] + 1.0 - stagger : 1.0;
    }
}

static int corkscrew_setup(mm_interp *ip, const mm_domains_result *dom, double stagger)
{
    size_t n = ip->n, nr = dom->nres;
    int *r0 = mm_alloc_array(nr + 1, sizeof *r0), *r1 = mm_alloc_array(nr + 1, sizeof *r1);
    double *rw = mm_alloc_array(nr + 1, sizeof *rw);
    ip->nd = dom->ndomains;
    ip->full = mm_alloc_array(ip->nd, sizeof *ip->full);
    ip->rel = mm_alloc_array(ip->nd, sizeof *ip->rel);
    ip->lo = mm_alloc_array(ip->nd, sizeof *ip->lo);
    ip->hi = mm_alloc_array(ip->nd, sizeof *ip->hi);
    int rc = r0 && r1 && rw && ip->full && ip->rel && ip->lo && ip->hi ? domain_motions(ip, dom)
                                                                       : -1;
    if (!rc) {
        schedule(ip, dom, stagger);
        residue_weights(dom, r0, r1, rw);
        for (size_t k = 0; k < n; k++) {
            size_t r = dom->res_of[k];
            ip->d0[k] = r == NOGROUP ? -1 : r0[r];
            ip->d1[k] = r == NOGROUP ? -1 : r1[r];
            ip->w[k] = r == NOGROUP ? 0 : rw[r];
        }
    }
    free(r0);
    free(r1);
    free(rw);
    return rc;
}

int mm_interp_create(int method, size_t n, const double *a, const double *b,
                     const mm_domains_result *dom, double stagger, mm_interp **out, mm_err *err)
{
    if (!(stagger >= 0 && stagger < 1))
        return mm_err_set(err, MM_EINVAL, "the stagger is in [0, 1), not %g", stagger);
    if (method != MM_INTERP_CORKSCREW && method != MM_INTERP_LINEAR)
        return mm_err_set(err, MM_EINVAL, "interpolation method %d is not corkscrew or linear",
                          method);
    if (method == MM_INTERP_CORKSCREW && (!dom || dom->n != n || !dom->ndomains))
        return mm_err_set(err, MM_EINVAL, "the corkscrew morph needs the particles' domains");
    mm_interp *ip = calloc(1, sizeof *ip);
    if (!ip)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    ip->method = method;
    ip->n = n;
    ip->a = mm_alloc_array(n + 1, 3 * sizeof *ip->a);
    ip->b = mm_alloc_array(n + 1, 3 * sizeof *ip->b);
    ip->d0 = mm_alloc_array(n + 1, sizeof *ip->d0);
    ip->d1 = mm_alloc_array(n + 1, sizeof *ip->d1);
    ip->w = mm_alloc_array(n + 1, sizeof *ip->w);
    if (!ip->a || !ip->b || !ip->d0 || !ip->d1 || !ip->w)
        goto fail;
    memcpy(ip->a, a, 3 * n * sizeof *a);
    memcpy(ip->b, b, 3 * n * sizeof *b);
    if (method == MM_INTERP_CORKSCREW && corkscrew_setup(ip, dom, stagger))
        goto fail;
    *out = ip;
    return MM_OK;
fail:
    mm_interp_free(ip);
    return mm_err_set(err, MM_ENOMEM, "out of memory");
}

/* Corkscrew: each domain at t is the fixed domain's screw after its own
 * relative screw; a particle blends two domains and adds t of its
 * residual. */
static void corkscrew_frame(const mm_interp *ip, double t, double *x)
{
    mm_xform part[64], fx;
    screw_xform(&ip->fixed, t, &fx);
    for (size_t j = 0; j < ip->nd && j < 64; j++) {
        mm_xform rel;
        double tj = t <= ip->lo[j] ? 0 : t >= ip->hi[j] ? 1 : (t - ip->lo[j]) / (ip->hi[j] - ip->lo[j]);
        screw_xform(&ip->rel[j], tj, &rel);
        mm_xform_compose(&fx, &rel, &part[j]);
    }
    for (size_t k = 0; k < ip->n; k++) {
        const double *a = ip->a + 3 * k, *b = ip->b + 3 * k;
        if (ip->d0[k] < 0 || ip->d0[k] >= 64 || ip->d1[k] >= 64) {
            for (int d = 0; d < 3; d++)
                x[3 * k + d] = (1 - t) * a[d] + t * b[d];
            continue;
        }
        double p0[3], p1[3], e0[3], e1[3], w = ip->w[k];
        mm_xform_apply(&part[ip->d0[k]], a, p0);
        mm_xform_apply(&part[ip->d1[k]], a, p1);
        mm_xform_apply(&ip->full[ip->d0[k]], a, e0);
        mm_xform_apply(&ip->full[ip->d1[k]], a, e1);
        for (int d = 0; d < 3; d++)
            x[3 * k + d] = (1 - w) * p0[d] + w * p1[d] + t * (b[d] - (1 - w) * e0[d] - w * e1[d]);
    }
}

void mm_interp_frame(const mm_interp *ip, double t, double *x)
{
    if (ip->method == MM_INTERP_CORKSCREW) {
        corkscrew_frame(ip, t, x);
        return;
    }
    for (size_t k = 0; k < 3 * ip->n; k++)
        x[k] = (1 - t) * ip->a[k] + t * ip->b[k];
}
