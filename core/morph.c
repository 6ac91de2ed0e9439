#include "core/morph.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/clock.h"

void mm_morph_opts_default(mm_morph_opts *o)
{
    o->frames = 50;
    o->method = MM_INTERP_CORKSCREW;
    o->stagger = 0.15;
    o->rate = MM_RATE_LINEAR;
    o->domains = 0;
    o->rigid_groups = 1;
    o->restore_bonds = 1;
    o->iterations = 200;
    o->restore_angles = 1;
    o->relief = 1;
    o->quality = 1;
}

void mm_morph_result_free(mm_morph_result *r)
{
    if (!r)
        return;
    free(r->xyz);
    free(r->r);
    free(r->quality);
    free(r->linear_quality);
    free(r->displacement);
    mm_domains_free(r->domains);
    free(r);
}

/* The morph's precomputed state: B in A's frame, each group's own rigid
 * motion, and the bond lengths at both ends. */
typedef struct work {
    size_t n, ngroups;
    double *bp;          /* B brought into A's frame */
    size_t *gid;         /* dense group of each particle, or MM_MORPH_NOGROUP */
    mm_xform *gxf;       /* per group: A's members onto B's */
    double *gpivot;      /* per group: centroid of A's members */
    double *la, *lb;     /* per bond */
    mm_quality_topo *topo; /* the chemistry restored and measured (NULL: bonds only) */
    mm_domains_result *dom; /* the domains, or NULL */
    mm_interp *ip;       /* corkscrew or linear; NULL: per-residue bodies */
} work;

static double dist(const double *p, const double *q)
{
    double x = p[0] - q[0], y = p[1] - q[1], z = p[2] - q[2];
    return sqrt(x * x + y * y + z * z);
}

static void inverse_apply(const mm_xform *xf, const double *p, double *out)
{
    double d[3] = {p[0] - xf->t[0], p[1] - xf->t[1], p[2] - xf->t[2]};
    for (int r = 0; r < 3; r++)
        out[r] = (xf->R[r] * d[0] + xf->R[3 + r] * d[1] + xf->R[6 + r] * d[2]) / xf->scale;
}

static int by_size(const void *pa, const void *pb)
{
    size_t a = *(const size_t *)pa, b = *(const size_t *)pb;
    return (a > b) - (a < b);
}

/* Renumbers the caller's group ids 0 .. ngroups-1 (in order of id). */
static int dense_groups(const mm_morph_input *in, work *w)
{
    size_t n = in->npairs, *ids = mm_alloc_array(n, sizeof *ids), m = 0;
    if (!ids)
        return -1;
    for (size_t k = 0; k < n; k++)
        if (in->group && in->group[k] != MM_MORPH_NOGROUP)
            ids[m++] = in->group[k];
    qsort(ids, m, sizeof *ids, by_size);
    size_t u = 0;
    for (size_t k = 0; k < m; k++)
        if (u == 0 || ids[k] != ids[u - 1])
            ids[u++] = ids[k];
    for (size_t k = 0; k < n; k++) {
        w->gid[k] = MM_MORPH_NOGROUP;
        if (!in->group || in->group[k] == MM_MORPH_NOGROUP)
            continue;
        size_t lo = 0, hi = u;
        while (lo < hi) {
            size_t mid = (lo + hi) / 2;
            if (ids[mid] < in->group[k])
                lo = mid + 1;
            else
                hi = mid;
        }
        w->gid[k] = lo;
    }
    w->ngroups = u;
    free(ids);
    return 0;
}

/* Each group's own rigid motion from A to B (in A's frame); groups of fewer
 * than three particles keep the identity and move particle by particle. */
static int fit_groups(const mm_morph_input *in, work *w, mm_err *err)
{
    size_t n = in->npairs, g = w->ngroups;
    size_t *start = mm_calloc_array(g + 1, sizeof *start), *order = mm_alloc_array(n, sizeof *order);
    double *pa = mm_alloc_array(n, 3 * sizeof *pa), *pb = mm_alloc_array(n, 3 * sizeof *pb);
    int rc = start && order && pa && pb ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; !rc && k < n; k++)
        if (w->gid[k] != MM_MORPH_NOGROUP)
            start[w->gid[k] + 1]++;
    for (size_t q = 0; !rc && q < g; q++)
        start[q + 1] += start[q];
    for (size_t k = 0, *fill = start; !rc && k < n; k++)
        if (w->gid[k] != MM_MORPH_NOGROUP)
            order[fill[w->gid[k]]++] = k;
    for (size_t q = g; !rc && q > 0; q--)
        start[q] = start[q - 1];
    if (!rc)
        start[0] = 0;
    for (size_t q = 0; !rc && q < g; q++) {
        size_t m = start[q + 1] - start[q];
        double *c = w->gpivot + 3 * q;
        c[0] = c[1] = c[2] = 0;
        for (size_t j = 0; j < m; j++) {
            size_t k = order[start[q] + j];
            memcpy(pa + 3 * j, in->a + 3 * k, 3 * sizeof *pa);
            memcpy(pb + 3 * j, w->bp + 3 * k, 3 * sizeof *pb);
            for (int d = 0; d < 3; d++)
                c[d] += in->a[3 * k + d] / (double)m;
        }
        mm_align_result fit;
        mm_xform_identity(&w->gxf[q]);
        if (m >= 3 && mm_align_fit(m, pa, pb, NULL, 0, &fit, err) == MM_OK)
            w->gxf[q] = fit.xf;
    }
    free(start);
    free(order);
    free(pa);
    free(pb);
    return rc;
}

/* Gauss–Seidel sweeps over the bonds towards their interpolated lengths. */
static void restore(double *x, const mm_morph_input *in, const work *w, double t, int sweeps)
{
    for (int s = 0; s < sweeps; s++) {
        double worst = 0;
        for (size_t b = 0; b < in->nbonds; b++) {
            double *p = x + 3 * in->bonds[b].i, *q = x + 3 * in->bonds[b].j;
            double target = (1 - t) * w->la[b] + t * w->lb[b];
            double d[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
            double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (len < 1e-9)
                continue;
            double f = 0.5 * (len - target) / len;
            worst = fabs(len - target) > worst ? fabs(len - target) : worst;
            for (int k = 0; k < 3; k++) {
                p[k] += f * d[k];
                q[k] -= f * d[k];
            }
        }
        if (worst < 1e-3)
            break;
    }
}

/* How far bond b lies outside the range of its two end-point lengths. */
static double bond_dev(const double *x, const mm_morph_input *in, const work *w, size_t b)
{
    double len = dist(x + 3 * in->bonds[b].i, x + 3 * in->bonds[b].j);
    double lo = fmin(w->la[b], w->lb[b]), hi = fmax(w->la[b], w->lb[b]);
    return len > hi ? len - hi : (len < lo ? lo - len : 0);
}

/* The frame at t in the common (A) frame, before any restoration: each
 * group as a body (slerp about its centroid) plus its residual, or each
 * particle on a straight line. */
static void interpolate(const mm_morph_input *in, const mm_morph_opts *o, const work *w, double t,
                        double *x)
{
    if (w->ip)
        mm_interp_frame(w->ip, t, x);
    for (size_t k = 0; !w->ip && k < in->npairs; k++) {
        const double *a = in->a + 3 * k, *b = w->bp + 3 * k;
        size_t g = o->rigid_groups ? w->gid[k] : MM_MORPH_NOGROUP;
        if (g == MM_MORPH_NOGROUP) {
            for (int d = 0; d < 3; d++)
                x[3 * k + d] = (1 - t) * a[d] + t * b[d];
            continue;
        }
        mm_xform part;
        double full[3];
        mm_align_xform_lerp(&w->gxf[g], w->gpivot + 3 * g, t, &part);
        mm_xform_apply(&part, a, x + 3 * k);
        mm_xform_apply(&w->gxf[g], a, full);
        for (int d = 0; d < 3; d++)
            x[3 * k + d] += t * (b[d] - full[d]);
    }
}

static double rms_between(const double *x, const double *y, size_t n)
{
    double s = 0;
    for (size_t k = 0; k < 3 * n; k++)
        s += (x[k] - y[k]) * (x[k] - y[k]);
    return n ? sqrt(s / (double)n) : 0;
}

/* Restores the interpolated frame x (scratch: 3n) at t and measures it
 * into *q (when q). */
static int restore_frame(const mm_morph_input *in, const mm_morph_opts *o, const work *w,
                         double t, double *x, double *scratch, mm_quality_row *q, mm_err *err)
{
    int rc = MM_OK, inner = t > 0 && t < 1;
    memcpy(scratch, x, 3 * in->npairs * sizeof *x);
    if (o->restore_bonds && inner && w->topo && o->restore_angles)
        rc = mm_quality_restore(w->topo, t, o->iterations, o->relief, x, err);
    else if (o->restore_bonds && inner)
        restore(x, in, w, t, o->iterations);
    if (!rc && q && w->topo && !(rc = mm_quality_measure(w->topo, x, q, err)))
        q->restore_rmsd = rms_between(x, scratch, in->npairs);
    return rc;
}

/* Frame at t: interpolated, restored and measured in the common (A) frame,
 * then moved by the global motion.  The linear baseline is measured in the
 * same frame (scratch holds it last). */
static int one_frame(const mm_morph_input *in, const mm_morph_opts *o, const work *w, double t,
                     double *x, double *scratch, mm_quality_row *q, mm_quality_row *lq,
                     double *dev, double *cadev, double *secs, mm_err *err)
{
    interpolate(in, o, w, t, x);
    double t0 = mm_clock_now();
    int rc = restore_frame(in, o, w, t, x, scratch, q, err);
    double t1 = mm_clock_now();
    for (size_t b = 0; b < in->nbonds; b++) {
        double d = bond_dev(x, in, w, b);
        double *worst = in->bonds[b].kind == MM_BOND_CA ? cadev : dev;
        *worst = d > *worst ? d : *worst;
    }
    if (!rc && lq && w->topo) {
        for (size_t k = 0; k < 3 * in->npairs; k++)
            scratch[k] = (1 - t) * in->a[k] + t * w->bp[k];
        rc = mm_quality_measure(w->topo, scratch, lq, err);
    }
    secs[0] = t1 - t0;
    secs[1] = mm_clock_now() - t1;
    mm_xform global;
    mm_align_xform_lerp(&in->xf, in->pivot, t, &global);
    mm_xform_apply_n(&global, in->npairs, x, x);
    return rc;
}

static double linear_dev(const mm_morph_input *in, const work *w, size_t frames)
{
    double worst = 0, p[3], q[3];
    for (size_t f = 1; f + 1 < frames; f++) {
        double t = (double)f / (double)(frames - 1);
        for (size_t b = 0; b < in->nbonds; b++) {
            size_t i = in->bonds[b].i, j = in->bonds[b].j;
            for (int d = 0; d < 3; d++) {
                p[d] = (1 - t) * in->a[3 * i + d] + t * w->bp[3 * i + d];
                q[d] = (1 - t) * in->a[3 * j + d] + t * w->bp[3 * j + d];
            }
            double len = dist(p, q), lo = fmin(w->la[b], w->lb[b]), hi = fmax(w->la[b], w->lb[b]);
            double dv = len > hi ? len - hi : (len < lo ? lo - len : 0);
            worst = dv > worst ? dv : worst;
        }
    }
    return worst;
}

static void work_free(work *w)
{
    free(w->bp);
    free(w->gid);
    free(w->gxf);
    free(w->gpivot);
    free(w->la);
    free(w->lb);
    mm_quality_topo_free(w->topo);
    mm_domains_free(w->dom);
    mm_interp_free(w->ip);
}

static int prepare(const mm_morph_input *in, const mm_morph_opts *o, work *w, mm_err *err)
{
    size_t n = in->npairs, nb = in->nbonds;
    memset(w, 0, sizeof *w);
    w->n = in->npairs;
    w->bp = mm_alloc_array(n, 3 * sizeof *w->bp);
    w->gid = mm_alloc_array(n, sizeof *w->gid);
    w->gxf = mm_alloc_array(n, sizeof *w->gxf);
    w->gpivot = mm_alloc_array(n, 3 * sizeof *w->gpivot);
    w->la = mm_alloc_array(nb, sizeof *w->la);
    w->lb = mm_alloc_array(nb, sizeof *w->lb);
    if (!w->bp || !w->gid || !w->gxf || !w->gpivot || !w->la || !w->lb || dense_groups(in, w))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; k < in->npairs; k++)
        inverse_apply(&in->xf, in->b + 3 * k, w->bp + 3 * k);
    for (size_t b = 0; b < in->nbonds; b++) {
        w->la[b] = dist(in->a + 3 * in->bonds[b].i, in->a + 3 * in->bonds[b].j);
        w->lb[b] = dist(w->bp + 3 * in->bonds[b].i, w->bp + 3 * in->bonds[b].j);
    }
    int need = (o->restore_bonds && o->restore_angles) || o->quality;
    int rc = need ? mm_quality_topo_create(n, in->atoms, in->bonds, nb, in->a, w->bp, &w->topo,
                                           err)
                  : MM_OK;
    return rc ? rc : fit_groups(in, w, err);
}

/* CA RMSD (all particles when none is named CA) and each particle's
 * displacement, A against B in A's frame. */
static int what_moved(const mm_morph_input *in, const work *w, mm_morph_result *res)
{
    size_t n = in->npairs, nca = 0;
    double sum = 0, all = 0;
    if (!(res->displacement = mm_alloc_array(n ? n : 1, sizeof *res->displacement)))
        return -1;
    for (size_t k = 0; k < n; k++) {
        double d = dist(in->a + 3 * k, w->bp + 3 * k);
        res->displacement[k] = d;
        all += d * d;
        if (in->atoms && !strcmp(in->atoms[k].name, "CA")) {
            sum += d * d;
            nca++;
        }
    }
    res->ca_rmsd = nca ? sqrt(sum / (double)nca) : (n ? sqrt(all / (double)n) : 0);
    return 0;
}

/* Frames are computed this many at a time (in parallel), then handed on
 * in order: the memory of a morph is that of one block. */
#define BLOCK 8

typedef struct block {
    double *x, *r, *scratch;
    int rc[BLOCK];
    mm_err err[BLOCK];
} block;

static void block_free(block *b)
{
    free(b->x);
    free(b->r);
    free(b->scratch);
}

static int block_alloc(block *b, size_t n, int radii)
{
    memset(b, 0, sizeof *b);
    size_t m = mm_size_mul(BLOCK, n ? n : 1);
    b->x = mm_alloc_array(m, 3 * sizeof *b->x);
    b->scratch = mm_alloc_array(m, 3 * sizeof *b->scratch);
    b->r = radii ? mm_alloc_array(m, sizeof *b->r) : NULL;
    return b->x && b->scratch && (b->r || !radii) ? 0 : -1;
}

/* Frames f0 .. f0 + m - 1 into the block (ends exact), their quality into
 * res; the first failure's status, its message in err. */
static int block_frames(const mm_morph_input *in, const mm_morph_opts *o, const work *w,
                        size_t f0, size_t m, block *bl, mm_morph_result *res, mm_err *err)
{
    size_t F = o->frames, n = in->npairs;
    double dev = res->max_bond_dev, cadev = res->max_ca_dev, tr = 0, tq = 0;
#pragma omp parallel for schedule(dynamic) reduction(max : dev, cadev) reduction(+ : tr, tq)
    for (long s = 0; s < (long)m; s++) {
        double secs[2];
        size_t f = f0 + (size_t)s;
        double t = mm_interp_rate_apply(o->rate, (double)f / (double)(F - 1));
        double *x = bl->x + 3 * n * (size_t)s;
        mm_quality_row *q = res->quality ? res->quality + f : NULL;
        mm_quality_row *lq = res->linear_quality ? res->linear_quality + f : NULL;
        bl->rc[s] = one_frame(in, o, w, t, x, bl->scratch + 3 * n * (size_t)s, q, lq, &dev,
                              &cadev, secs, &bl->err[s]);
        tr += secs[0];
        tq += secs[1];
        if (f == 0 || f == F - 1)
            memcpy(x, f == 0 ? in->a : in->b, 3 * n * sizeof *x);
        for (size_t k = 0; bl->r && k < n; k++)
            bl->r[(size_t)s * n + k] = (1 - t) * in->ra[k] + t * in->rb[k];
    }
    res->max_bond_dev = dev;
    res->max_ca_dev = cadev;
    res->t_restore += tr;
    res->t_quality += tq;
    for (size_t s = 0; s < m; s++)
        if (bl->rc[s]) {
            if (err)
                *err = bl->err[s];
            return bl->rc[s];
        }
    return MM_OK;
}

static int stream_frames(const mm_morph_input *in, const mm_morph_opts *o, const work *w,
                         mm_morph_frame_fn fn, void *user, mm_morph_result *res, mm_err *err)
{
    size_t F = o->frames, n = in->npairs;
    block bl;
    int rc = block_alloc(&bl, n, in->ra && in->rb) ? mm_err_set(err, MM_ENOMEM, "out of memory")
                                                    : MM_OK;
    for (size_t f0 = 0; !rc && f0 < F; f0 += BLOCK) {
        size_t m = F - f0 < BLOCK ? F - f0 : BLOCK;
        rc = block_frames(in, o, w, f0, m, &bl, res, err);
        for (size_t s = 0; !rc && s < m; s++)
            rc = fn(user, f0 + s, bl.x + 3 * n * s, bl.r ? bl.r + n * s : NULL, err);
    }
    block_free(&bl);
    return rc;
}

static int result_alloc(const mm_morph_opts *o, int quality, mm_morph_result **out, mm_err *err)
{
    mm_morph_result *res = calloc(1, sizeof *res);
    if (res && quality) {
        res->quality = mm_calloc_array(o->frames, sizeof *res->quality);
        res->linear_quality = mm_calloc_array(o->frames, sizeof *res->linear_quality);
    }
    if (!res || (quality && (!res->quality || !res->linear_quality))) {
        mm_morph_result_free(res);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    *out = res;
    return MM_OK;
}

/* The domains (corkscrew, or when asked for) and the interpolation. */
static int prepare_method(const mm_morph_input *in, const mm_morph_opts *o, work *w, mm_err *err)
{
    int rc = MM_OK;
    if ((o->method == MM_INTERP_CORKSCREW || o->domains) && in->group)
        rc = mm_domains_find(in->npairs, in->a, w->bp, in->group, in->atoms, NULL, &w->dom, err);
    if (rc == MM_EINVAL)
        rc = MM_OK;    /* too few residues for domains: the corkscrew is a straight line */
    if (!rc && o->method != MM_INTERP_RESIDUE)
        rc = mm_interp_create(o->method == MM_INTERP_CORKSCREW && !w->dom ? MM_INTERP_LINEAR
                              : o->method, in->npairs, in->a, w->bp, w->dom, o->stagger,
                              &w->ip, err);
    return rc;
}

int mm_morph_stream(const mm_morph_input *in, const mm_morph_opts *o, mm_morph_frame_fn fn,
                    void *user, mm_morph_result **out, mm_err *err)
{
    work w;
    mm_morph_result *res = NULL;
    if (o->frames < 2)
        return mm_err_set(err, MM_EINVAL, "a morph needs at least 2 frames");
    int rc = prepare(in, o, &w, err);
    rc = rc ? rc : prepare_method(in, o, &w, err);
    int quality = o->quality && w.topo;
    rc = rc ? rc : result_alloc(o, quality, &res, err);
    if (!rc && what_moved(in, &w, res))
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    rc = rc ? rc : stream_frames(in, o, &w, fn, user, res, err);
    if (!rc) {
        res->frames = o->frames;
        res->linear_max_bond_dev = linear_dev(in, &w, o->frames);
        if (quality) {
            mm_quality_worst(res->quality, o->frames, &res->worst);
            mm_quality_worst(res->linear_quality, o->frames, &res->linear_worst);
        }
        res->domains = w.dom;
        w.dom = NULL;
    }
    work_free(&w);
    if (rc) {
        mm_morph_result_free(res);
        return rc;
    }
    *out = res;
    return MM_OK;
}

/* mm_morph_run's collector: frame f into the result's arrays. */
typedef struct collect {
    double *xyz, *r;
    size_t n;
} collect;

static int collect_frame(void *user, size_t f, const double *xyz, const double *r, mm_err *err)
{
    collect *c = user;
    (void)err;
    memcpy(c->xyz + 3 * c->n * f, xyz, 3 * c->n * sizeof *xyz);
    if (r && c->r)
        memcpy(c->r + c->n * f, r, c->n * sizeof *r);
    return MM_OK;
}

int mm_morph_run(const mm_morph_input *in, const mm_morph_opts *o, mm_morph_result **out,
                 mm_err *err)
{
    size_t F = o->frames, n = in->npairs;
    if (F < 2)
        return mm_err_set(err, MM_EINVAL, "a morph needs at least 2 frames");
    collect c = {mm_alloc_array(mm_size_mul(F, n ? n : 1), 3 * sizeof *c.xyz), NULL, n};
    if (in->ra && in->rb)
        c.r = mm_alloc_array(mm_size_mul(F, n ? n : 1), sizeof *c.r);
    mm_morph_result *res = NULL;
    int rc = !c.xyz || (in->ra && in->rb && !c.r) ? mm_err_set(err, MM_ENOMEM, "out of memory")
                                                   : mm_morph_stream(in, o, collect_frame, &c,
                                                                     &res, err);
    if (rc) {
        free(c.xyz);
        free(c.r);
        return rc;
    }
    res->xyz = c.xyz;
    res->r = c.r;
    *out = res;
    return MM_OK;
}
