/* core/match_refine.c — shape mode: progressive refinement from the roots
 * to the atoms (see core/match.h, "Shape matching", step 3).
 *
 * The invariant that keeps pairs one-to-one or one-to-many: a sphere may
 * gain a partner only while it has none, or while every partner it has is
 * matched to it alone.  With deg(x) the number of partners of x and
 * first(x) one of them, a target t is open when deg(t) != 1 or
 * deg(first(t)) == 1 (a sphere with two partners or more is the centre of a
 * star whose leaves have no other partner).  Every pass adds pairs from
 * unmatched spheres to distinct open targets only, so no pair ever has both
 * ends shared.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/kdtree.h"
#include "core/lap.h"
#include "core/unionfind.h"
#include "core/match_impl.h"

/* One step: A's level la against B's level lb. */
typedef struct step {
    size_t la, lb, n[2];
    const mm_hnode *nd[2];
    double *ta;           /* 3·n[0]: A's centres under their transform */
    double *ra;           /* n[0]: A's radii scaled */
    double rbar2, vbar, s3;
    size_t *deg[2], *first[2];
    size_t *grp[2];       /* group of every node */
    size_t ngroups;
    size_t *gstart[2], *gmem[2];  /* members of group g: gmem[k][gstart[k][g] ..] */
    size_t *sub;          /* local: subtree of every A node (or NULL) */
    mm_pairvec pairs;
} step;

typedef struct refine {
    mm_shape_ctx *c;
    const mm_match_opts *o;
    size_t nsteps;
    size_t local_step;    /* first step with local motions (nsteps: none) */
    size_t local_level;   /* A's level at local_step */
    size_t nsub;
    mm_xform *sub_xf;     /* one per subtree */
    double *work;         /* 3 · na scratch */
    size_t *cand;         /* scratch lists */
    size_t *cand2;
} refine;

static void step_free(step *st)
{
    free(st->ta);
    free(st->ra);
    for (int k = 0; k < 2; k++) {
        free(st->deg[k]);
        free(st->first[k]);
        free(st->grp[k]);
        free(st->gstart[k]);
        free(st->gmem[k]);
    }
    free(st->sub);
    mm_pairvec_free(&st->pairs);
    memset(st, 0, sizeof *st);
}

static int step_alloc(step *st, const refine *R, size_t s)
{
    memset(st, 0, sizeof *st);
    st->la = mm_match_step_level(R->c->h[0], s);
    st->lb = mm_match_step_level(R->c->h[1], s);
    size_t lv[2] = {st->la, st->lb};
    for (int k = 0; k < 2; k++) {
        st->n[k] = R->c->h[k]->count[lv[k]];
        st->nd[k] = R->c->h[k]->level[lv[k]];
        st->deg[k] = mm_calloc_array(st->n[k] + 1, sizeof *st->deg[k]);
        st->first[k] = mm_calloc_array(st->n[k] + 1, sizeof *st->first[k]);
        st->grp[k] = mm_calloc_array(st->n[k] + 1, sizeof *st->grp[k]);
        if (!st->deg[k] || !st->first[k] || !st->grp[k])
            return -1;
    }
    st->ta = mm_alloc_array(st->n[0], 3 * sizeof *st->ta);
    st->ra = mm_alloc_array(st->n[0] + 1, sizeof *st->ra);
    st->sub = mm_alloc_array(st->n[0] + 1, sizeof *st->sub);
    return st->ta && st->ra && st->sub ? 0 : -1;
}

/* Transformed A centres and the level means that normalise the costs. */
static void step_geometry(step *st, const refine *R)
{
    double s = R->c->xf.scale, sr2 = 0.0, sv = 0.0;
    st->s3 = s * s * s;
    for (size_t i = 0; i < st->n[0]; i++) {
        const mm_xform *xf = st->sub[i] != MM_HNONE ? &R->sub_xf[st->sub[i]]
                                                    : &R->c->xf;
        mm_xform_apply(xf, st->nd[0][i].c, st->ta + 3 * i);
        st->ra[i] = xf->scale * st->nd[0][i].r;
        sr2 += st->ra[i] * st->ra[i];
        sv += st->s3 * st->nd[0][i].volume;
    }
    for (size_t j = 0; j < st->n[1]; j++) {
        sr2 += st->nd[1][j].r * st->nd[1][j].r;
        sv += st->nd[1][j].volume;
    }
    double m = (double)(st->n[0] + st->n[1]);
    st->rbar2 = sr2 / m > 1e-12 ? sr2 / m : 1.0;
    st->vbar = sv / m > 1e-12 ? sv / m : 1.0;
}

/* W of the edge between A node a and B node b (see core/match.h). */
static double edge_w(const refine *R, const step *st, size_t a, size_t b)
{
    const mm_match_opts *o = R->o;
    const mm_hnode *na = &st->nd[0][a], *nb = &st->nd[1][b];
    double d2 = 0.0;
    for (int k = 0; k < 3; k++) {
        double d = st->ta[3 * a + k] - nb->c[k];
        d2 += d * d;
    }
    double pi = d2 - st->ra[a] * st->ra[a] - nb->r * nb->r;
    double w = o->c1 * (pi + 2.0 * st->ra[a] * nb->r) / st->rbar2;
    if (o->c2 > 0.0)
        w += o->c2 * mm_shape_dt(o, na, nb);
    if (o->c3 > 0.0)
        w += o->c3 * fabs(st->s3 * na->volume - nb->volume) / st->vbar;
    if (o->c4 > 0.0)
        w += o->c4 * mm_shape_fu(R->c, st->la, a, st->lb, b);
    return w;
}

/* W with the roles given by side: side 0 means x is in A. */
static double edge_side(const refine *R, const step *st, int side, size_t x,
                        size_t t)
{
    return side == 0 ? edge_w(R, st, x, t) : edge_w(R, st, t, x);
}

static int is_open(const step *st, int k, size_t t)
{
    return st->deg[k][t] != 1 || st->deg[1 - k][st->first[k][t]] == 1;
}

/* Adds the pair of x (on side k, unmatched) and t (other side, open). */
static int add_pair(step *st, int k, size_t x, size_t t)
{
    size_t a = k == 0 ? x : t, b = k == 0 ? t : x;
    if (mm_pairvec_push(&st->pairs, a, b))
        return -1;
    if (st->deg[0][a]++ == 0)
        st->first[0][a] = b;
    if (st->deg[1][b]++ == 0)
        st->first[1][b] = a;
    return 0;
}

/* ---- groups ---- */

/* Groups of the previous step's stars, numbered by their lowest A node. */
static int group_ids(const step *prev, size_t **out, size_t *ngroups)
{
    size_t na = prev->n[0], nb = prev->n[1];
    size_t *p = mm_alloc_array(na + nb + 1, sizeof *p);
    size_t *id = mm_alloc_array(na + nb + 1, sizeof *id);
    if (!p || !id) {
        free(p);
        free(id);
        return -1;
    }
    for (size_t i = 0; i < na + nb; i++) {
        p[i] = i;
        id[i] = MM_HNONE;
    }
    for (size_t k = 0; k < prev->pairs.n; k++) {
        mm_uf_union(p, prev->pairs.v[k].a, na + prev->pairs.v[k].b);
    }
    size_t g = 0;
    for (size_t i = 0; i < na + nb; i++) {
        size_t root = mm_uf_find(p, i);
        if (id[root] == MM_HNONE)
            id[root] = g++;
        id[i] = id[root];
    }
    free(p);
    *out = id;
    *ngroups = g;
    return 0;
}

/* Group of every node of side k from its parent's group, and the member
 * lists (ascending node index inside each group). */
static int members(step *st, const step *prev, const size_t *gid, int k)
{
    size_t off = k == 0 ? 0 : prev->n[0];
    int same = k == 0 ? st->la == prev->la : st->lb == prev->lb;
    size_t n = st->n[k], g = st->ngroups;
    st->gstart[k] = mm_calloc_array(g + 2, sizeof *st->gstart[k]);
    st->gmem[k] = mm_alloc_array(n + 1, sizeof *st->gmem[k]);
    if (!st->gstart[k] || !st->gmem[k])
        return -1;
    for (size_t i = 0; i < n; i++) {
        size_t parent = same ? i : st->nd[k][i].parent;
        st->grp[k][i] = gid[off + parent];
        st->gstart[k][st->grp[k][i] + 1]++;
    }
    for (size_t q = 0; q < g; q++)
        st->gstart[k][q + 1] += st->gstart[k][q];
    size_t *cur = mm_alloc_array(g + 1, sizeof *cur);
    if (!cur)
        return -1;
    memcpy(cur, st->gstart[k], g * sizeof *cur);
    for (size_t i = 0; i < n; i++)
        st->gmem[k][cur[st->grp[k][i]]++] = i;
    free(cur);
    return 0;
}

static int make_groups(step *st, const step *prev)
{
    size_t *gid = NULL;
    if (group_ids(prev, &gid, &st->ngroups))
        return -1;
    int bad = members(st, prev, gid, 0) || members(st, prev, gid, 1);
    free(gid);
    return bad ? -1 : 0;
}

/* ---- assignment passes inside a group ---- */

enum { PASS_TOL = 1, PASS_FREE = 2 };

/* One LAP between side k's nodes rows and the other side's nodes cols,
 * edges above tol left out; the assigned pairs are added (*added counts
 * them). */
static int assign(refine *R, step *st, int k, const size_t *rows, size_t nr,
                  const size_t *cols, size_t nc, double tol, size_t *added,
                  mm_err *err)
{
    *added = 0;
    if (nr == 0 || nc == 0)
        return MM_OK;
    double *cost = mm_alloc_array(mm_size_mul(nr, nc), sizeof *cost);
    long *r2c = mm_alloc_array(nr, sizeof *r2c);
    int rc = MM_OK;
    if (!cost || !r2c) {
        rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
        goto done;
    }
    for (size_t q = 0; q < nr * nc; q++) {
        double w = edge_side(R, st, k, rows[q / nc], cols[q % nc]);
        cost[q] = w <= tol ? w : INFINITY;
    }
    rc = mm_lap_solve(nr, nc, cost, r2c, NULL, err);
    for (size_t i = 0; rc == MM_OK && i < nr; i++)
        if (r2c[i] >= 0) {
            if (add_pair(st, k, rows[i], cols[r2c[i]]))
                rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
            (*added)++;
        }
done:
    free(cost);
    free(r2c);
    return rc;
}

/* One LAP between the unmatched nodes of side k in group g and the open
 * nodes of the other side in g (PASS_FREE: the unmatched ones only), edges
 * above the tolerance left out with PASS_TOL.  *added counts new pairs. */
static int lap_pass(refine *R, step *st, int k, size_t g, int how,
                    size_t *added, mm_err *err)
{
    size_t *rows = R->cand, *cols = R->cand2, nr = 0, nc = 0;
    for (size_t q = st->gstart[k][g]; q < st->gstart[k][g + 1]; q++)
        if (st->deg[k][st->gmem[k][q]] == 0)
            rows[nr++] = st->gmem[k][q];
    for (size_t q = st->gstart[1 - k][g]; q < st->gstart[1 - k][g + 1]; q++) {
        size_t t = st->gmem[1 - k][q];
        if ((how & PASS_FREE) ? st->deg[1 - k][t] == 0 : is_open(st, 1 - k, t))
            cols[nc++] = t;
    }
    double tol = (how & PASS_TOL) ? R->o->tolerance : INFINITY;
    return assign(R, st, k, rows, nr, cols, nc, tol, added, err);
}

/* Assignment passes in every group: for both sides in turn, one pass, or
 * (repeat) passes until one adds nothing. */
static int solve_groups(refine *R, step *st, int how, int repeat, mm_err *err)
{
    for (size_t g = 0; g < st->ngroups; g++)
        for (int k = 0; k < 2; k++)
            for (;;) {
                size_t added;
                int rc = lap_pass(R, st, k, g, how, &added, err);
                if (rc != MM_OK)
                    return rc;
                if (added == 0 || !repeat)
                    break;
            }
    return MM_OK;
}

/* ---- migration and fallbacks ---- */

static const double *centre(const step *st, int k, size_t i)
{
    return k == 0 ? st->ta + 3 * i : st->nd[1][i].c;
}

static double radius(const step *st, int k, size_t i)
{
    return k == 0 ? st->ra[i] : st->nd[1][i].r;
}

/* The search radius that can hold an edge within the tolerance for x. */
static double reach(const refine *R, const step *st, int k, size_t x,
                    double rmax_other)
{
    if (R->o->c1 <= 0.0)
        return INFINITY;
    double rx = radius(st, k, x);
    double d2 = R->o->tolerance / R->o->c1 * st->rbar2 +
                (rx + rmax_other) * (rx + rmax_other);
    return sqrt(d2);
}

static int migrate_side(refine *R, step *st, int k, const mm_kdtree *other,
                        double rmax_other, int free_only, mm_err *err)
{
    mm_kdtree_hits hits = {0};
    int rc = MM_OK;
    for (size_t x = 0; x < st->n[k] && rc == MM_OK; x++) {
        if (st->deg[k][x] != 0)
            continue;
        double rr = reach(R, st, k, x, rmax_other);
        if (rr < 0.0)
            continue;
        rc = mm_kdtree_radius(other, centre(st, k, x), rr, &hits, err);
        /* An unmatched target first, so that pairs stay one-to-one where
         * they can. */
        double best = INFINITY;
        size_t bt = 0;
        int best_free = 0;
        for (size_t h = 0; rc == MM_OK && h < hits.n; h++) {
            size_t t = hits.idx[h];
            int free_t = st->deg[1 - k][t] == 0;
            double w = is_open(st, 1 - k, t) && (free_t || !free_only)
                       ? edge_side(R, st, k, x, t) : INFINITY;
            if (w <= R->o->tolerance &&
                (free_t > best_free || (free_t == best_free && w < best))) {
                best = w;
                bt = t;
                best_free = free_t;
            }
        }
        if (rc == MM_OK && isfinite(best) && add_pair(st, k, x, bt))
            rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
    }
    mm_kdtree_hits_free(&hits);
    return rc;
}

/* Best open target of x inside its group, tolerance ignored. */
static int best_in_group(refine *R, step *st, int k, size_t x)
{
    size_t g = st->grp[k][x], bt = 0;
    double best = INFINITY;
    for (size_t q = st->gstart[1 - k][g]; q < st->gstart[1 - k][g + 1]; q++) {
        size_t t = st->gmem[1 - k][q];
        if (!is_open(st, 1 - k, t))
            continue;
        double w = edge_side(R, st, k, x, t);
        if (w < best) {
            best = w;
            bt = t;
        }
    }
    return isfinite(best) ? add_pair(st, k, x, bt) : 0;
}

/* Removes the pair (a, b) and repairs first() of both ends. */
static void remove_pair(step *st, size_t a, size_t b)
{
    size_t keep = 0;
    for (size_t q = 0; q < st->pairs.n; q++)
        if (!(st->pairs.v[q].a == a && st->pairs.v[q].b == b))
            st->pairs.v[keep++] = st->pairs.v[q];
    st->pairs.n = keep;
    st->deg[0][a]--;
    st->deg[1][b]--;
    for (size_t q = 0; q < st->pairs.n; q++) {
        if (st->pairs.v[q].a == a)
            st->first[0][a] = st->pairs.v[q].b;
        if (st->pairs.v[q].b == b)
            st->first[1][b] = st->pairs.v[q].a;
    }
}

/* Nearest open target on the whole level; when there is none, the nearest
 * sphere leaves the star it is a leaf of (its centre keeps a partner). */
static int nearest_anywhere(step *st, int k, size_t x)
{
    const double *p = centre(st, k, x);
    size_t bo = 0, ba = 0;
    double dopen = INFINITY, dany = INFINITY;
    for (size_t t = 0; t < st->n[1 - k]; t++) {
        const double *q = centre(st, 1 - k, t);
        double d2 = 0.0;
        for (int c = 0; c < 3; c++)
            d2 += (p[c] - q[c]) * (p[c] - q[c]);
        if (is_open(st, 1 - k, t) && d2 < dopen) {
            dopen = d2;
            bo = t;
        }
        if (d2 < dany) {
            dany = d2;
            ba = t;
        }
    }
    if (isfinite(dopen))
        return add_pair(st, k, x, bo);
    size_t centre_node = st->first[1 - k][ba];
    if (k == 0)
        remove_pair(st, centre_node, ba);
    else
        remove_pair(st, ba, centre_node);
    return add_pair(st, k, x, ba);
}

static int fallbacks(refine *R, step *st, mm_err *err)
{
    for (int k = 0; k < 2; k++)
        for (size_t x = 0; x < st->n[k]; x++)
            if (st->deg[k][x] == 0 && best_in_group(R, st, k, x))
                return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    for (int k = 0; k < 2; k++)
        for (size_t x = 0; x < st->n[k]; x++)
            if (st->deg[k][x] == 0 && nearest_anywhere(st, k, x))
                return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    return MM_OK;
}

static size_t count_unmatched(const step *st, int k)
{
    size_t u = 0;
    for (size_t i = 0; i < st->n[k]; i++)
        u += st->deg[k][i] == 0;
    return u;
}

static double max_radius(const step *st, int k)
{
    double m = 0.0;
    for (size_t i = 0; i < st->n[k]; i++)
        m = fmax(m, radius(st, k, i));
    return m;
}

/* Migration: unmatched spheres look at the whole level within the
 * tolerance (free_only: unmatched targets only). */
static int migrate(refine *R, step *st, int free_only, mm_err *err)
{
    int rc = MM_OK;
    for (int k = 0; k < 2 && rc == MM_OK; k++) {
        if (count_unmatched(st, k) == 0)
            continue;
        int o = 1 - k;
        double *pts = R->work;
        for (size_t i = 0; i < st->n[o]; i++)
            memcpy(pts + 3 * i, centre(st, o, i), 3 * sizeof *pts);
        mm_kdtree *tree = NULL;
        rc = mm_kdtree_create(st->n[o], pts, &tree, err);
        if (rc == MM_OK)
            rc = migrate_side(R, st, k, tree, max_radius(st, o), free_only, err);
        mm_kdtree_free(tree);
    }
    return rc;
}

/* One LAP between all unmatched spheres of the level on both sides, edges
 * up to wide_tol only (skipped when either side has more than
 * WIDE_MAX of them: the dense assignment would be too slow). */
#define WIDE_MAX 1200
static int wide_pass(refine *R, step *st, double wide_tol, mm_err *err)
{
    size_t *rows = R->cand, *cols = R->cand2, nr = 0, nc = 0;
    for (size_t i = 0; i < st->n[0]; i++)
        if (st->deg[0][i] == 0)
            rows[nr++] = i;
    for (size_t j = 0; j < st->n[1]; j++)
        if (st->deg[1][j] == 0)
            cols[nc++] = j;
    if (nr > WIDE_MAX || nc > WIDE_MAX)
        return MM_OK;
    size_t added;
    return assign(R, st, 0, rows, nr, cols, nc, wide_tol, &added, err);
}

/* The order prefers one-to-one pairs: inside the groups within the
 * tolerance, migration to unmatched spheres, inside the groups beyond the
 * tolerance, and only then the paper's repeated passes that make
 * one-to-many pairs, migration to matched spheres and the fallbacks. */
static int assign_step(refine *R, step *st, mm_err *err)
{
    int rc = solve_groups(R, st, PASS_TOL | PASS_FREE, 0, err);
    if (rc == MM_OK)
        rc = migrate(R, st, 1, err);
    if (rc == MM_OK)
        rc = solve_groups(R, st, PASS_FREE, 0, err);
    if (rc == MM_OK)
        rc = wide_pass(R, st, 16.0 * R->o->tolerance, err);
    if (rc == MM_OK)
        rc = solve_groups(R, st, PASS_TOL, 1, err);
    if (rc == MM_OK)
        rc = migrate(R, st, 0, err);
    return rc == MM_OK ? fallbacks(R, st, err) : rc;
}

/* ---- refits ---- */

/* Robust fit of the pairs whose A node passes keep (sub == MM_HNONE: all):
 * sets *xf and *fitted = 1 when there were enough pairs and the fit
 * worked, *fitted = 0 when not (the caller keeps its transform).  Returns
 * MM_OK, or MM_ENOMEM: running out of memory must not silently become
 * "no refit", which would change the answer. */
static int fit_pairs(refine *R, const step *st, size_t sub, mm_xform *xf, int *fitted,
                     mm_err *err)
{
    double *a = R->work, *b = R->work + 3 * st->pairs.n;
    size_t m = 0;
    for (size_t q = 0; q < st->pairs.n; q++) {
        size_t i = st->pairs.v[q].a, j = st->pairs.v[q].b;
        if (sub != MM_HNONE && st->sub[i] != sub)
            continue;
        memcpy(a + 3 * m, st->nd[0][i].c, 3 * sizeof *a);
        memcpy(b + 3 * m, st->nd[1][j].c, 3 * sizeof *b);
        m++;
    }
    *fitted = 0;
    if (m < 4)
        return MM_OK;
    mm_robust_opts ro;
    mm_robust_opts_default(&ro);
    ro.cutoff = fmax(2.0, sqrt(st->rbar2));
    ro.flags = R->o->scale ? MM_ALIGN_SCALE : 0;
    mm_robust_result res;
    mm_err fit_err;
    int rc = mm_align_robust(m, a, b, NULL, &ro, &res, NULL, &fit_err);
    if (rc == MM_ENOMEM)
        return mm_err_set(err, rc, "match: %s", fit_err.msg);
    if (rc == MM_OK) {
        *xf = res.fit.xf;
        *fitted = 1;
    }
    return MM_OK;
}

/* Trimmed RMSD of the level-0 spheres below A node i of level lv. */
static double subtree_trimmed(const refine *R, size_t lv, size_t i,
                              const mm_xform *xf)
{
    const mm_hierarchy *h = R->c->h[0];
    const mm_hnode *nd = &h->level[lv][i];
    return mm_shape_trimmed_rmsd(R->c, xf, nd->leaf_count,
                                 h->leaves + nd->leaf_first, R->work);
}

/* A refit is kept only when it does not raise the trimmed RMSD (globally,
 * or of the subtree's spheres with local motions): after the global search
 * the transform is at a minimum of that measure, and pairs of two
 * independently built hierarchies must not pull it away. */
static int refit(refine *R, const step *st, size_t s, mm_err *err)
{
    mm_xform xf;
    int fitted, rc;
    if (s < R->local_step) {
        if ((rc = fit_pairs(R, st, MM_HNONE, &xf, &fitted, err)) != MM_OK)
            return rc;
        if (fitted) {
            const mm_spheres *sa = R->c->s[0];
            double now = mm_shape_trimmed_rmsd(R->c, &R->c->xf, sa->n, NULL, R->work);
            if (mm_shape_trimmed_rmsd(R->c, &xf, sa->n, NULL, R->work) <= now)
                R->c->xf = xf;
        }
        return MM_OK;
    }
    for (size_t k = 0; k < R->nsub; k++) {
        if ((rc = fit_pairs(R, st, k, &xf, &fitted, err)) != MM_OK)
            return rc;
        if (!fitted)
            continue;
        double now = subtree_trimmed(R, R->local_level, k, &R->sub_xf[k]);
        if (subtree_trimmed(R, R->local_level, k, &xf) <= now)
            R->sub_xf[k] = xf;
    }
    return MM_OK;
}

/* ---- the steps ---- */

/* Subtree of every A node: none before the local step, itself at it, the
 * parent's after it. */
static void assign_subtrees(refine *R, step *st, const step *prev, size_t s)
{
    for (size_t i = 0; i < st->n[0]; i++) {
        if (s < R->local_step)
            st->sub[i] = MM_HNONE;
        else if (s == R->local_step)
            st->sub[i] = i;
        else
            st->sub[i] = prev->sub[st->la == prev->la ? i : st->nd[0][i].parent];
    }
    if (s == R->local_step) {
        R->nsub = st->n[0];
        for (size_t k = 0; k < R->nsub; k++)
            R->sub_xf[k] = R->c->xf;
    }
}

static int record_step(mm_match_result *r, size_t s, const step *st)
{
    mm_match_level *lv = &r->steps[s];
    lv->level_a = st->la;
    lv->level_b = st->lb;
    lv->n = st->pairs.n;
    lv->pairs = mm_alloc_array(st->pairs.n + 1, sizeof *lv->pairs);
    if (!lv->pairs)
        return -1;
    memcpy(lv->pairs, st->pairs.v, st->pairs.n * sizeof *lv->pairs);
    return 0;
}

static int run_step(refine *R, step *st, const step *prev, size_t s,
                    mm_err *err)
{
    if (step_alloc(st, R, s))
        return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    assign_subtrees(R, st, prev, s);
    step_geometry(st, R);
    if (make_groups(st, prev))
        return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    int rc = assign_step(R, st, err);
    if (rc != MM_OK)
        return rc;
    mm_pairvec_sort(&st->pairs);
    return refit(R, st, s, err);
}

static int refine_init(refine *R, mm_shape_ctx *c)
{
    memset(R, 0, sizeof *R);
    R->c = c;
    R->o = c->o;
    const mm_hierarchy *ha = c->h[0], *hb = c->h[1];
    R->nsteps = ha->nlevels > hb->nlevels ? ha->nlevels : hb->nlevels;
    R->local_step = R->nsteps;
    for (size_t s = 0; c->o->local && s < R->nsteps; s++) {
        size_t la = mm_match_step_level(ha, s);
        if (la > 0 && ha->count[la] >= c->o->local_nodes) {
            R->local_step = s;
            R->local_level = la;
            break;
        }
    }
    size_t nmax = ha->count[0] > hb->count[0] ? ha->count[0] : hb->count[0];
    R->work = mm_alloc_array(ha->count[0] + hb->count[0] + 1, 6 * sizeof *R->work);
    R->cand = mm_alloc_array(nmax + 1, sizeof *R->cand);
    R->cand2 = mm_alloc_array(nmax + 1, sizeof *R->cand2);
    R->sub_xf = mm_alloc_array(ha->count[0] + 1, sizeof *R->sub_xf);
    return R->work && R->cand && R->cand2 && R->sub_xf ? 0 : -1;
}

static void refine_free(refine *R)
{
    free(R->work);
    free(R->cand);
    free(R->cand2);
    free(R->sub_xf);
}

/* Step 0: the two roots. */
static int root_step(refine *R, step *st)
{
    if (step_alloc(st, R, 0))
        return -1;
    for (size_t i = 0; i < st->n[0]; i++)
        st->sub[i] = MM_HNONE;
    return add_pair(st, 0, 0, 0);
}

int mm_shape_refine(mm_shape_ctx *c, mm_match_result *r, mm_pairvec *out,
                    mm_err *err)
{
    refine R;
    step prev = {0}, cur = {0};
    int rc = MM_OK;
    if (refine_init(&R, c) ||
        !(r->steps = mm_calloc_array(R.nsteps, sizeof *r->steps)) || root_step(&R, &prev) ||
        record_step(r, 0, &prev)) {
        rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
        goto done;
    }
    r->nsteps = 1;
    for (size_t s = 1; s < R.nsteps; s++) {
        rc = run_step(&R, &cur, &prev, s, err);
        if (rc == MM_OK && record_step(r, s, &cur))
            rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
        if (rc != MM_OK)
            goto done;
        r->nsteps = s + 1;
        step_free(&prev);
        prev = cur;
        memset(&cur, 0, sizeof cur);
    }
    for (size_t q = 0; q < prev.pairs.n; q++)
        if (mm_pairvec_push(out, prev.pairs.v[q].a, prev.pairs.v[q].b)) {
            rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
            break;
        }
done:
    step_free(&prev);
    step_free(&cur);
    refine_free(&R);
    return rc;
}
