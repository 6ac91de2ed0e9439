/* core/match_shape.c — shape mode: the hierarchies and the global alignment
 * (see core/match.h, "Shape matching", steps 1 and 2). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/clock.h"
#include "core/kdtree.h"
#include "core/lap.h"
#include "core/match_impl.h"

static const double PI = 3.14159265358979323846;

/* ---- occupancy grid ---- */

struct mm_occgrid {
    double lo[3], h;
    size_t dim[3];
    unsigned char *cell;    /* one bit a voxel: 8 times less memory to
                               miss in than a byte each (the lookups of
                               the rotation samples are random) */
};

static void occ_bounds(const mm_spheres *s, double margin, double lo[3],
                       double hi[3])
{
    for (int k = 0; k < 3; k++) {
        lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
    for (size_t i = 0; i < s->n; i++)
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], s->xyz[3 * i + k] - s->r[i] - margin);
            hi[k] = fmax(hi[k], s->xyz[3 * i + k] + s->r[i] + margin);
        }
}

/* Marks the voxels whose centre lies inside ball i (inflated). */
static void occ_mark(mm_occgrid *g, const double *c, double rad)
{
    size_t from[3], to[3];
    for (int k = 0; k < 3; k++) {
        double a = floor((c[k] - rad - g->lo[k]) / g->h);
        double b = floor((c[k] + rad - g->lo[k]) / g->h);
        from[k] = a < 0 ? 0 : (size_t)a;
        to[k] = b >= (double)g->dim[k] ? g->dim[k] - 1 : (size_t)b;
    }
    double r2 = rad * rad;
    for (size_t x = from[0]; x <= to[0]; x++) {
        double dx = g->lo[0] + ((double)x + 0.5) * g->h - c[0];
        for (size_t y = from[1]; y <= to[1]; y++) {
            double dy = g->lo[1] + ((double)y + 0.5) * g->h - c[1];
            size_t row = (x * g->dim[1] + y) * g->dim[2];
            for (size_t z = from[2]; z <= to[2]; z++) {
                double dz = g->lo[2] + ((double)z + 0.5) * g->h - c[2];
                if (dx * dx + dy * dy + dz * dz <= r2)
                    g->cell[(row + z) >> 3] |= (unsigned char)(1u << ((row + z) & 7));
            }
        }
    }
}

int mm_occgrid_create(const mm_spheres *s, double margin, double h,
                      mm_occgrid **out, mm_err *err)
{
    double lo[3], hi[3];
    occ_bounds(s, margin, lo, hi);
    /* Coarsen the voxels for huge inputs: at most 2^26 cells. */
    for (;;) {
        double cells = 1.0;
        for (int k = 0; k < 3; k++)
            cells *= floor((hi[k] - lo[k]) / h) + 1.0;
        if (cells <= 67108864.0)
            break;
        h *= 1.25;
    }
    mm_occgrid *g = calloc(1, sizeof *g);
    if (!g)
        return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    g->h = h;
    size_t total = 1;
    for (int k = 0; k < 3; k++) {
        g->lo[k] = lo[k];
        g->dim[k] = (size_t)floor((hi[k] - lo[k]) / h) + 1;
        total = mm_size_mul(total, g->dim[k]);
    }
    g->cell = mm_calloc_array(total / 8 + 1, 1);
    if (!g->cell) {
        free(g);
        return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    }
    for (size_t i = 0; i < s->n; i++)
        occ_mark(g, s->xyz + 3 * i, s->r[i] + margin);
    *out = g;
    return MM_OK;
}

int mm_occgrid_inside(const mm_occgrid *g, const double p[3])
{
    size_t idx[3];
    for (int k = 0; k < 3; k++) {
        double f = floor((p[k] - g->lo[k]) / g->h);
        if (!(f >= 0.0 && f < (double)g->dim[k]))
            return 0;
        idx[k] = (size_t)f;
    }
    size_t at = (idx[0] * g->dim[1] + idx[1]) * g->dim[2] + idx[2];
    return (g->cell[at >> 3] >> (at & 7)) & 1;
}

void mm_occgrid_free(mm_occgrid *g)
{
    if (!g)
        return;
    free(g->cell);
    free(g);
}

double mm_occgrid_overlap(const mm_occgrid *g, const mm_xform *xf, size_t n,
                          const double *xyz)
{
    if (n == 0)
        return 0.0;
    size_t in = 0;
    for (size_t i = 0; i < n; i++) {
        double p[3];
        mm_xform_apply(xf, xyz + 3 * i, p);
        in += (size_t)mm_occgrid_inside(g, p);
    }
    return (double)in / (double)n;
}

/* ---- hierarchies ---- */

static int get_hierarchy(const mm_match_input *in, const mm_match_opts *o,
                         const mm_hierarchy **h, int *owns, double *t_h,
                         double *t_s, mm_err *err)
{
    if (in->hier) {
        *h = in->hier;
        *owns = 0;
        return MM_OK;
    }
    mm_hierarchy *built = NULL;
    double t0 = mm_clock_now();
    int rc = mm_hierarchy_build(in->sph, &built, err);
    double t1 = mm_clock_now();
    *t_h += t1 - t0;
    if (rc == MM_OK && o->c2 > 0.0)
        rc = mm_hierarchy_signatures(built, err);
    *t_s += mm_clock_now() - t1;
    if (rc != MM_OK) {
        mm_hierarchy_free(built);
        return rc;
    }
    *h = built;
    *owns = 1;
    return MM_OK;
}

static int leaf_positions(const mm_hierarchy *h, size_t **out)
{
    size_t n = h->count[0];
    size_t *pos = mm_alloc_array(n + 1, sizeof *pos);
    if (!pos)
        return -1;
    for (size_t i = 0; i < n; i++)
        pos[h->leaves[i]] = i;
    *out = pos;
    return 0;
}

/* Moves the k smallest of v[0, n) (k < n) to v[0, k), in no order:
 * Hoare's selection with a median-of-three pivot, O(n) expected (a full
 * sort made the trimmed RMSD of 100k atoms the refinement's hot spot). */
static void select_smallest(double *v, size_t n, size_t k)
{
    long lo = 0, hi = (long)n - 1, kk = (long)k;
    while (lo < hi) {
        long mid = lo + (hi - lo) / 2, i = lo, j = hi;
        double a = v[lo], b = v[mid], c = v[hi];
        double piv = a < b ? (b < c ? b : (a < c ? c : a)) : (a < c ? a : (b < c ? c : b));
        while (i <= j) {
            while (v[i] < piv)
                i++;
            while (v[j] > piv)
                j--;
            if (i <= j) {
                double t = v[i];
                v[i++] = v[j];
                v[j--] = t;
            }
        }
        if (kk <= j)
            hi = j;
        else if (kk >= i)
            lo = i;
        else
            return;
    }
}

/* The root mean square of the closest 60% of A's centres (idx, or the
 * first n) to B's under xf: the same set of distances a full sort kept,
 * summed in the order the (deterministic) selection leaves them. */
double mm_shape_trimmed_rmsd(const mm_shape_ctx *c, const mm_xform *xf,
                             size_t n, const size_t *idx, double *work)
{
    if (n == 0)
        return 0.0;
    for (size_t q = 0; q < n; q++) {
        double p[3], d2 = 0.0;
        mm_xform_apply(xf, c->s[0]->xyz + 3 * (idx ? idx[q] : q), p);
        mm_kdtree_nearest(c->tree_b, p, &d2);
        work[q] = d2;
    }
    size_t keep = (size_t)ceil(0.6 * (double)n), m = keep < 1 ? 1 : keep;
    if (m < n)
        select_smallest(work, n, m);
    double sum = 0.0;
    for (size_t q = 0; q < m; q++)
        sum += work[q];
    return sqrt(sum / (double)m);
}

/* ---- per-node terms ---- */

double mm_shape_dt(const mm_match_opts *o, const mm_hnode *a, const mm_hnode *b)
{
    return o->w1 * fabs((double)(a->beta1 - b->beta1)) +
           o->w2 * fabs((double)(a->beta2 - b->beta2));
}

static int node_contains(const mm_hierarchy *h, const size_t *pos, size_t lv,
                         size_t i, size_t leaf)
{
    const mm_hnode *nd = &h->level[lv][i];
    size_t p = pos[leaf];
    return p >= nd->leaf_first && p < nd->leaf_first + nd->leaf_count;
}

double mm_shape_fu(const mm_shape_ctx *c, size_t la, size_t a, size_t lb,
                   size_t b)
{
    double v = 0.0;
    for (size_t k = 0; k < c->o->n_user; k++) {
        int x = node_contains(c->h[0], c->pos[0], la, a, c->o->user[k][0]);
        int y = node_contains(c->h[1], c->pos[1], lb, b, c->o->user[k][1]);
        v += x != y;
    }
    return v;
}

/* ---- rotation samples ---- */

/* Sample i of n of the super-Fibonacci spiral (Alexa, CVPR 2022): uniform
 * unit quaternions, deterministic, no two alike. */
void mm_shape_rotation_sample(size_t i, size_t n, double R[9])
{
    const double phi = sqrt(2.0), psi = 1.533751168755204288118041;
    double s = (double)i + 0.5, t = s / (double)n;
    double r = sqrt(t), rr = sqrt(1.0 - t);
    double al = 2.0 * PI * s / phi, be = 2.0 * PI * s / psi;
    double q[4] = {r * sin(al), r * cos(al), rr * sin(be), rr * cos(be)};
    mm_align_quat_to_rotation(q, R);
}

/* x ↦ s·R·(x − ca) + cb as an mm_xform. */
static void about_centres(const double R[9], double s, const double ca[3],
                          const double cb[3], mm_xform *xf)
{
    memcpy(xf->R, R, sizeof xf->R);
    xf->scale = s;
    for (int k = 0; k < 3; k++)
        xf->t[k] = cb[k] - s * (R[3 * k] * ca[0] + R[3 * k + 1] * ca[1] +
                                R[3 * k + 2] * ca[2]);
}

typedef struct scored {
    double score;
    size_t id;
} scored;

static int scored_desc(const void *x, const void *y)
{
    const scored *p = x, *q = y;
    if (p->score != q->score)
        return p->score > q->score ? -1 : 1;
    return p->id < q->id ? -1 : (p->id > q->id);
}

enum {
    MAX_CAND = 64,
    MAX_RESERVE = 40    /* sampled rotations held back for more seeds */
};
/* A global pose whose overlap is below this has room to improve (rigid
 * copies reach 1): the reserve of sampled rotations is refined too. */
static const double OV_SEEDS = 0.95;
/* Poses within this of the best score count as alternatives (a
 * permutation of identical chains scores the same, up to the jitter). */
static const double AMBIG_SCORE = 0.005;
/* Two poses are distinct when A's centres move by more than this (Å RMS)
 * between them. */
static const double AMBIG_MOVE = 2.0;

typedef struct global {
    const mm_match_opts *o;
    mm_shape_ctx *ctx;
    const double *ca, *cb;  /* root centres */
    double s;               /* scale */
    const mm_kdtree *tree_b;
    mm_xform cand[MAX_CAND];
    double score[MAX_CAND], ov[MAX_CAND], trim[MAX_CAND];
    size_t ncand;
    mm_xform reserve[MAX_RESERVE]; /* the next sampled rotations, best first */
    size_t nreserve;
    const mm_occgrid *soft; /* B's union inflated by 1 Å */
    double *psub;           /* A's centres for the polish (at most 1000) */
    size_t npsub;
} global;

/* x ↦ Δ·(xf(x) − p) + p: xf followed by the rotation Δ about p. */
static void turn_about(const double D[9], const double p[3], mm_xform *xf)
{
    mm_xform y = *xf;
    for (int i = 0; i < 3; i++) {
        y.t[i] = p[i];
        for (int j = 0; j < 3; j++) {
            y.R[3 * i + j] = D[3 * i] * xf->R[j] + D[3 * i + 1] * xf->R[3 + j] +
                             D[3 * i + 2] * xf->R[6 + j];
            y.t[i] += D[3 * i + j] * (xf->t[j] - p[j]);
        }
    }
    *xf = y;
}

/* The rotation by deg degrees about coordinate axis k. */
static void axis_turn(int k, double deg, double D[9])
{
    double c = cos(deg * PI / 180.0), s = sin(deg * PI / 180.0);
    int a = (k + 1) % 3, b = (k + 2) % 3;
    memset(D, 0, 9 * sizeof *D);
    D[4 * k] = 1.0;
    D[4 * a] = c;
    D[4 * b] = c;
    D[3 * a + b] = -s;
    D[3 * b + a] = s;
}

/* Hill-climbs a seed on the inflated grid before ICP: turns of ±step about
 * the three axes through B's centre and shifts of ±step/6 Å, the step going
 * 8°, 4°, 2°, 1°.  The samples lie some 15° apart, and from there trimmed
 * ICP on a few hundred centres stalls on large assemblies (a ring of five
 * chains sits 10 Å off at its rim); from a few degrees it converges. */
static void polish(const global *g, mm_xform *xf)
{
    double best = mm_occgrid_overlap(g->soft, xf, g->npsub, g->psub);
    for (double step = 8.0; step >= 1.0; step /= 2.0) {
        for (int it = 0, moved = 1; moved && it < 16; it++) {
            moved = 0;
            for (int k = 0; k < 12; k++) {
                mm_xform y = *xf;
                double sign = k % 2 ? -1.0 : 1.0, D[9];
                if (k < 6) {
                    axis_turn(k / 2, sign * step, D);
                    turn_about(D, g->cb, &y);
                } else {
                    y.t[(k - 6) / 2] += sign * step / 6.0;
                }
                double v = mm_occgrid_overlap(g->soft, &y, g->npsub, g->psub);
                if (v > best) {
                    best = v;
                    *xf = y;
                    moved = 1;
                }
            }
        }
    }
}

/* Scores every sample on the inflated grid and keeps the best n_refine at
 * least 20 degrees apart as candidates. */
static int sample_rotations(global *g, const mm_occgrid *soft, mm_err *err)
{
    const mm_spheres *sa = g->ctx->s[0];
    size_t n = g->o->n_rotations, stride = sa->n / 4000 + 1;
    size_t m = (sa->n + stride - 1) / stride;
    scored *sc = mm_alloc_array(n, sizeof *sc);
    double *sub = mm_alloc_array(m, 3 * sizeof *sub);
    if (!sc || !sub) {
        free(sc);
        free(sub);
        return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    }
    for (size_t i = 0; i < m; i++)
        memcpy(sub + 3 * i, sa->xyz + 3 * i * stride, 3 * sizeof *sub);
    for (size_t i = 0; i < n; i++) {
        double R[9];
        mm_xform xf;
        mm_shape_rotation_sample(i, n, R);
        about_centres(R, g->s, g->ca, g->cb, &xf);
        sc[i] = (scored){mm_occgrid_overlap(soft, &xf, m, sub), i};
    }
    qsort(sc, n, sizeof *sc, scored_desc);
    size_t want = g->o->n_refine ? g->o->n_refine : 1;
    if (g->o->c2 > 0.0 || g->o->c4 > 0.0)
        want *= 3;
    if (want > 48)
        want = 48;
    for (size_t k = 0; k < n && g->nreserve < MAX_RESERVE; k++) {
        double R[9];
        mm_shape_rotation_sample(sc[k].id, n, R);
        int close = 0;
        for (size_t c = 0; c < g->ncand && !close; c++)
            close = mm_align_rotation_angle(R, g->cand[c].R) < 20.0;
        for (size_t c = 0; c < g->nreserve && !close; c++)
            close = mm_align_rotation_angle(R, g->reserve[c].R) < 20.0;
        if (close)
            continue;
        if (g->ncand < want)
            about_centres(R, g->s, g->ca, g->cb, &g->cand[g->ncand++]);
        else
            about_centres(R, g->s, g->ca, g->cb, &g->reserve[g->nreserve++]);
    }
    free(sc);
    free(sub);
    return MM_OK;
}

/* ---- the paper's exhaustive assignment of the coarsest spheres ---- */

typedef struct perm_search {
    const mm_hnode *x, *y;  /* the smaller side (x) into the larger (y) */
    size_t m, n;
    size_t cur[6], best[6];
    unsigned char used[6];
    double best_rmsd;
    unsigned flags;
    int swapped;            /* 1: x is B's level */
} perm_search;

static void perm_eval(perm_search *p)
{
    double a[18], b[18], w[6];
    for (size_t i = 0; i < p->m; i++) {
        const mm_hnode *xa = &p->x[i], *yb = &p->y[p->cur[i]];
        const mm_hnode *na = p->swapped ? yb : xa, *nb = p->swapped ? xa : yb;
        memcpy(a + 3 * i, na->c, sizeof na->c);
        memcpy(b + 3 * i, nb->c, sizeof nb->c);
        w[i] = fmin(na->volume, nb->volume) + 1e-9;
    }
    mm_align_result res;
    if (mm_align_fit(p->m, a, b, w, p->flags, &res, NULL) != MM_OK)
        return;
    if (res.rmsd_after < p->best_rmsd) {
        p->best_rmsd = res.rmsd_after;
        memcpy(p->best, p->cur, sizeof p->best);
    }
}

static void perm_rec(perm_search *p, size_t i)
{
    if (i == p->m) {
        perm_eval(p);
        return;
    }
    for (size_t j = 0; j < p->n; j++) {
        if (p->used[j])
            continue;
        p->used[j] = 1;
        p->cur[i] = j;
        perm_rec(p, i + 1);
        p->used[j] = 0;
    }
}

/* The finest step whose levels both hold at most 6 spheres (and the
 * smaller at least 3); returns 0 when there is none. */
static int exhaustive_levels(const mm_hierarchy *ha, const mm_hierarchy *hb,
                             size_t *la, size_t *lb)
{
    size_t steps = ha->nlevels > hb->nlevels ? ha->nlevels : hb->nlevels;
    int found = 0;
    for (size_t s = 0; s < steps; s++) {
        size_t x = mm_match_step_level(ha, s), y = mm_match_step_level(hb, s);
        size_t cx = ha->count[x], cy = hb->count[y];
        if (cx > 6 || cy > 6)
            break;
        if (cx >= 3 && cy >= 3) {
            *la = x;
            *lb = y;
            found = 1;
        }
    }
    return found;
}

static void exhaustive_candidate(global *g)
{
    const mm_hierarchy *ha = g->ctx->h[0], *hb = g->ctx->h[1];
    size_t la, lb;
    if (!exhaustive_levels(ha, hb, &la, &lb))
        return;
    perm_search p = {.best_rmsd = INFINITY,
                     .flags = g->o->scale ? MM_ALIGN_SCALE : 0};
    p.swapped = ha->count[la] > hb->count[lb];
    p.x = p.swapped ? hb->level[lb] : ha->level[la];
    p.y = p.swapped ? ha->level[la] : hb->level[lb];
    p.m = p.swapped ? hb->count[lb] : ha->count[la];
    p.n = p.swapped ? ha->count[la] : hb->count[lb];
    perm_rec(&p, 0);
    if (!isfinite(p.best_rmsd))
        return;
    memcpy(p.cur, p.best, sizeof p.cur);
    double a[18], b[18], w[6];
    for (size_t i = 0; i < p.m; i++) {
        const mm_hnode *xa = &p.x[i], *yb = &p.y[p.cur[i]];
        const mm_hnode *na = p.swapped ? yb : xa, *nb = p.swapped ? xa : yb;
        memcpy(a + 3 * i, na->c, sizeof na->c);
        memcpy(b + 3 * i, nb->c, sizeof nb->c);
        w[i] = fmin(na->volume, nb->volume) + 1e-9;
    }
    mm_align_result res;
    if (mm_align_fit(p.m, a, b, w, p.flags, &res, NULL) == MM_OK)
        g->cand[g->ncand++] = res.xf;
}

/* With user pairs to honour (c4 > 0, at least 3 pairs), their own fit is
 * one more candidate: symmetric shapes have many equally good rotations
 * and the samples need not contain the one the user means. */
static void user_candidate(global *g)
{
    size_t n = g->o->n_user;
    if (g->o->c4 <= 0.0 || n < 3)
        return;
    double *a = mm_alloc_array(n, 3 * sizeof *a), *b = mm_alloc_array(n, 3 * sizeof *b);
    mm_align_result res;
    if (a && b) {
        for (size_t k = 0; k < n; k++) {
            memcpy(a + 3 * k, g->ctx->s[0]->xyz + 3 * g->o->user[k][0], 3 * sizeof *a);
            memcpy(b + 3 * k, g->ctx->s[1]->xyz + 3 * g->o->user[k][1], 3 * sizeof *b);
        }
        if (mm_align_fit(n, a, b, NULL, g->o->scale ? MM_ALIGN_SCALE : 0,
                         &res, NULL) == MM_OK)
            g->cand[g->ncand++] = res.xf;
    }
    free(a);
    free(b);
}

/* ---- candidate scores ---- */

/* Dt summed over the assignment (by power distance alone) that xf induces
 * at every coarse step with at most 64 spheres a side. */
static int coarse_dt(const global *g, const mm_xform *xf, double *out,
                     mm_err *err)
{
    const mm_hierarchy *ha = g->ctx->h[0], *hb = g->ctx->h[1];
    double cost[64 * 64], sum = 0.0;
    long r2c[64];
    size_t steps = ha->nlevels > hb->nlevels ? ha->nlevels : hb->nlevels;
    for (size_t s = 0; s < steps; s++) {
        size_t x = mm_match_step_level(ha, s), y = mm_match_step_level(hb, s);
        size_t cx = ha->count[x], cy = hb->count[y];
        if (cx > 64 || cy > 64)
            break;
        for (size_t i = 0; i < cx; i++) {
            double p[3], ra = xf->scale * ha->level[x][i].r;
            mm_xform_apply(xf, ha->level[x][i].c, p);
            for (size_t j = 0; j < cy; j++) {
                const mm_hnode *nb = &hb->level[y][j];
                double d2 = 0.0;
                for (int k = 0; k < 3; k++)
                    d2 += (p[k] - nb->c[k]) * (p[k] - nb->c[k]);
                cost[i * cy + j] = d2 - (ra - nb->r) * (ra - nb->r);
            }
        }
        int rc = mm_lap_solve(cx, cy, cost, r2c, NULL, err);
        if (rc != MM_OK)
            return rc;
        for (size_t i = 0; i < cx; i++)
            if (r2c[i] >= 0)
                sum += mm_shape_dt(g->o, &ha->level[x][i], &hb->level[y][r2c[i]]);
    }
    *out = sum;
    return MM_OK;
}

/* User pairs whose spheres do not overlap under xf. */
static double user_violations(const global *g, const mm_xform *xf)
{
    const mm_spheres *sa = g->ctx->s[0], *sb = g->ctx->s[1];
    double v = 0.0;
    for (size_t k = 0; k < g->o->n_user; k++) {
        size_t i = g->o->user[k][0], j = g->o->user[k][1];
        double p[3], d2 = 0.0;
        mm_xform_apply(xf, sa->xyz + 3 * i, p);
        for (int c = 0; c < 3; c++)
            d2 += (p[c] - sb->xyz[3 * j + c]) * (p[c] - sb->xyz[3 * j + c]);
        double reach = xf->scale * sa->r[i] + sb->r[j];
        v += d2 > reach * reach;
    }
    return v;
}

static int candidate_score(const global *g, const mm_xform *xf, double *ov,
                           double *score, mm_err *err)
{
    const mm_spheres *sa = g->ctx->s[0];
    *ov = mm_occgrid_overlap(g->ctx->occ, xf, sa->n, sa->xyz);
    double dt = 0.0;
    if (g->o->c2 > 0.0) {
        int rc = coarse_dt(g, xf, &dt, err);
        if (rc != MM_OK)
            return rc;
    }
    double uv = g->o->c4 > 0.0 ? user_violations(g, xf) : 0.0;
    *score = *ov - g->o->c2 * dt - g->o->c4 * uv;
    return MM_OK;
}

/* Trimmed ICP of the m points a onto B from *xf; keeps the start when ICP
 * lowers the overlap of all of A. */
static int icp_refine(global *g, size_t m, const double *a, mm_xform *xf,
                      mm_err *err)
{
    const mm_spheres *sa = g->ctx->s[0], *sb = g->ctx->s[1];
    mm_icp_opts io;
    mm_icp_opts_default(&io);
    mm_icp_result res;
    int rc = mm_align_icp(m, a, sb->n, sb->xyz, g->tree_b, xf, &io, &res, err);
    if (rc != MM_OK)
        return rc;
    double before = mm_occgrid_overlap(g->ctx->occ, xf, sa->n, sa->xyz);
    double after = mm_occgrid_overlap(g->ctx->occ, &res.xf, sa->n, sa->xyz);
    if (after >= before)
        *xf = res.xf;
    return MM_OK;
}

/* Refines candidate k on the m points sub and scores it. */
static int refine_candidate(global *g, size_t k, size_t m, const double *sub,
                            double *work, mm_err *err)
{
    const mm_spheres *sa = g->ctx->s[0];
    polish(g, &g->cand[k]);
    int rc = icp_refine(g, m, sub, &g->cand[k], err);
    if (rc == MM_OK)
        rc = candidate_score(g, &g->cand[k], &g->ov[k], &g->score[k], err);
    if (rc == MM_OK)
        g->trim[k] = mm_shape_trimmed_rmsd(g->ctx, &g->cand[k], sa->n, NULL, work);
    return rc;
}

/* The best of candidates [0, n): the highest score, equal scores (common:
 * the overlap counts centres, and symmetric shapes have many perfect
 * rotations) to the lower trimmed RMSD, then the earlier. */
static size_t best_candidate(const global *g, size_t n)
{
    size_t b = 0;
    for (size_t k = 1; k < n; k++)
        if (g->score[k] > g->score[b] ||
            (g->score[k] == g->score[b] && g->trim[k] < g->trim[b]))
            b = k;
    return b;
}

/* RMS displacement of A's (strided) centres between two poses. */
static double pose_distance(size_t m, const double *sub, const mm_xform *x,
                            const mm_xform *y)
{
    double sum = 0.0;
    for (size_t i = 0; i < m; i++) {
        double p[3], q[3];
        mm_xform_apply(x, sub + 3 * i, p);
        mm_xform_apply(y, sub + 3 * i, q);
        for (int k = 0; k < 3; k++)
            sum += (p[k] - q[k]) * (p[k] - q[k]);
    }
    return m ? sqrt(sum / (double)m) : 0.0;
}

/* The distinct poses scoring within AMBIG_SCORE of the winner b (b first,
 * then by score), into the result: more than one means the shapes cannot
 * tell them apart (identical chains permuted). */
static void alternatives(const global *g, size_t b, size_t m, const double *sub,
                         mm_match_result *r)
{
    size_t idx[MAX_CAND], n = 0;
    idx[n++] = b;
    for (size_t k = 0; k < g->ncand; k++) {
        if (k == b || g->score[k] < g->score[b] - AMBIG_SCORE)
            continue;
        int same = 0;
        for (size_t q = 0; q < n && !same; q++)
            same = pose_distance(m, sub, &g->cand[k], &g->cand[idx[q]]) <= AMBIG_MOVE;
        if (!same)
            idx[n++] = k;
    }
    for (size_t i = 2; i < n; i++)
        for (size_t j = i; j > 1 && g->score[idx[j]] > g->score[idx[j - 1]]; j--) {
            size_t t = idx[j];
            idx[j] = idx[j - 1];
            idx[j - 1] = t;
        }
    r->n_alternatives = n < MM_MATCH_MAX_ALT ? n : MM_MATCH_MAX_ALT;
    for (size_t i = 0; i < r->n_alternatives; i++) {
        const mm_xform *x = &g->cand[idx[i]];
        r->alternatives[i] = (mm_match_alt){
            .score = g->score[idx[i]], .overlap = g->ov[idx[i]],
            .angle = mm_align_rotation_angle(x->R, g->cand[b].R),
            .move = pose_distance(m, sub, x, &g->cand[b])};
    }
}

/* Candidates are refined on at most 600 of A's centres (evenly strided),
 * the winner then on all of them.  When the best overlap is below OV_SEEDS
 * the reserve of sampled rotations is refined as well (more seeds), so a
 * partial fit is not kept where the shapes allow a better one; so it is
 * when another pose scores as well (a symmetric assembly), so that the
 * report lists its other symmetric poses too. */
static int pick_best(global *g, mm_match_result *r, mm_err *err)
{
    const mm_spheres *sa = g->ctx->s[0];
    size_t stride = sa->n / 600 + 1, m = (sa->n + stride - 1) / stride;
    double *sub = mm_alloc_array(m, 3 * sizeof *sub);
    double *work = mm_alloc_array(sa->n + 1, sizeof *work);
    int rc = sub && work ? MM_OK : mm_err_set(err, MM_ENOMEM, "match: out of memory");
    for (size_t i = 0; i < m && rc == MM_OK; i++)
        memcpy(sub + 3 * i, sa->xyz + 3 * i * stride, 3 * sizeof *sub);
    for (size_t k = 0; k < g->ncand && rc == MM_OK; k++)
        rc = refine_candidate(g, k, m, sub, work, err);
    size_t b = 0;
    if (rc == MM_OK && g->ncand > 0) {
        b = best_candidate(g, g->ncand);
        alternatives(g, b, m, sub, r);
        if (g->ov[b] < OV_SEEDS || r->n_alternatives > 1) {
            for (size_t k = 0; k < g->nreserve && g->ncand < MAX_CAND && rc == MM_OK; k++) {
                g->cand[g->ncand] = g->reserve[k];
                rc = refine_candidate(g, g->ncand++, m, sub, work, err);
            }
            if (rc == MM_OK)
                b = best_candidate(g, g->ncand);
        }
    }
    if (rc == MM_OK && g->ncand > 0) {
        g->ctx->xf = g->cand[b];
        alternatives(g, b, m, sub, r);
    }
    free(work);
    free(sub);
    if (rc == MM_OK && stride > 1)
        rc = icp_refine(g, sa->n, sa->xyz, &g->ctx->xf, err);
    if (rc == MM_OK)
        g->ctx->overlap = mm_occgrid_overlap(g->ctx->occ, &g->ctx->xf, sa->n,
                                             sa->xyz);
    return rc;
}

static int global_alignment(mm_shape_ctx *c, mm_match_result *r, mm_err *err)
{
    const mm_hierarchy *ha = c->h[0], *hb = c->h[1];
    const mm_hnode *ra = &ha->level[ha->nlevels - 1][0];
    const mm_hnode *rb = &hb->level[hb->nlevels - 1][0];
    global g = {.o = c->o, .ctx = c, .ca = ra->c, .cb = rb->c,
                .s = c->o->scale && ra->r > 0 ? rb->r / ra->r : 1.0};
    mm_occgrid *soft = NULL;
    const mm_spheres *sa = c->s[0];
    size_t pstride = sa->n / 1000 + 1;
    g.npsub = (sa->n + pstride - 1) / pstride;
    g.psub = mm_alloc_array(g.npsub, 3 * sizeof *g.psub);
    int rc = g.psub ? mm_occgrid_create(c->s[1], 1.0, 0.5, &soft, err)
                    : mm_err_set(err, MM_ENOMEM, "match: out of memory");
    if (rc != MM_OK)
        goto done;
    for (size_t i = 0; i < g.npsub; i++)
        memcpy(g.psub + 3 * i, sa->xyz + 3 * i * pstride, 3 * sizeof *g.psub);
    g.soft = soft;
    g.tree_b = c->tree_b;
    rc = sample_rotations(&g, soft, err);
    if (rc != MM_OK)
        goto done;
    exhaustive_candidate(&g);
    user_candidate(&g);
    rc = pick_best(&g, r, err);
done:
    mm_occgrid_free(soft);
    free(g.psub);
    return rc;
}

int mm_match_by_shape(const mm_match_input *a, const mm_match_input *b,
                      const mm_match_opts *o, mm_match_result *r,
                      mm_pairvec *out, mm_err *err)
{
    mm_shape_ctx c = {.o = o, .s = {a->sph, b->sph}};
    mm_occgrid *occ = NULL;
    mm_kdtree *tree = NULL;
    int rc = get_hierarchy(a, o, &r->ha, &r->owns_ha, &r->t_hierarchy,
                           &r->t_signatures, err);
    if (rc == MM_OK)
        rc = get_hierarchy(b, o, &r->hb, &r->owns_hb, &r->t_hierarchy,
                           &r->t_signatures, err);
    if (rc != MM_OK)
        return rc;
    c.h[0] = r->ha;
    c.h[1] = r->hb;
    double t0 = mm_clock_now();
    if (leaf_positions(c.h[0], &c.pos[0]) || leaf_positions(c.h[1], &c.pos[1])) {
        rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
        goto done;
    }
    rc = mm_occgrid_create(b->sph, 0.0, 0.5, &occ, err);
    if (rc == MM_OK)
        rc = mm_kdtree_create(b->sph->n, b->sph->xyz, &tree, err);
    if (rc != MM_OK)
        goto done;
    c.occ = occ;
    c.tree_b = tree;
    rc = global_alignment(&c, r, err);
    double t1 = mm_clock_now();
    r->t_alignment = t1 - t0;
    r->overlap = c.overlap;
    r->xf_global = c.xf;
    if (rc == MM_OK)
        rc = mm_shape_refine(&c, r, out, err);
    if (rc == MM_OK)
        rc = mm_shape_domains(&c, r, out, err);
    r->xf_shape = c.xf;
    r->t_matching = mm_clock_now() - t1;
done:
    mm_occgrid_free(occ);
    mm_kdtree_free(tree);
    free(c.pos[0]);
    free(c.pos[1]);
    return rc;
}
