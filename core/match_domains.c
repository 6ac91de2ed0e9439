/* core/match_domains.c — shape mode: piecewise-rigid matching of domains
 * that move against the rest (AdK's LID and NMP against its CORE).
 *
 * After the global alignment and the refinement, the A atoms that one
 * rigid motion leaves far from B are the moving domains.  B's atoms left
 * far from the well-fitted A atoms fall into spatially connected groups
 * (separate in B: a domain that opened has left its partner), and each such
 * group gets its own global search: rotations on the super-Fibonacci set,
 * translations that put its centroid on A's badly fitted atoms, scored by
 * the share of its atoms inside the union of A's badly fitted spheres, the
 * best candidates refined by trimmed ICP.  A's atoms are then labelled by
 * the group whose placed atoms lie on them, and every label pairs its A and
 * B atoms by an assignment on squared distances under its own motion.
 * Nothing here reads names. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/lap.h"
#include "core/match_impl.h"
#include "core/unionfind.h"

enum {
    N_ROT = 2048,       /* rotation samples per group */
    N_PTS = 64,         /* strided points scored / translation targets */
    N_KEEP = 24,        /* candidates refined by ICP */
    MIN_GROUP = 40,     /* smaller leftover groups stay with the core */
    MAX_DOMAINS = 8,
    SEED_STRIDE = 8,    /* every so many A atoms seeds a local patch */
    N_HINGE = 64        /* hinge atoms of a group */
};
static const double SMOOTH_R = 6.0;  /* Å: neighbourhood of the median */
static const double CORE_BIAS = 0.3; /* Å: a domain must fit this much better */
static const double PATCH_R = 8.0;   /* Å: local patch of the last fit */
static const double HINGE_R = 4.0;   /* Å: group atom next to B's core */
static const double HINGE_W = 0.25;  /* weight of the hinge gap (Å per Å) */
static const double HINGE_S = 0.02;  /* the same in the sampling (per Å) */
static const double BAD_A = 1.5;     /* Å: smoothed distance of a bad A atom */
static const double LEFT_B = 2.0;    /* Å: smoothed distance of a leftover B atom */
static const double LINK = 2.2;      /* Å: leftover B atoms in one group */
static const double CLAIM = 2.0;     /* Å: A atom on a placed group */
static const double OV_FLEX = 0.95;  /* global overlap below: not rigid copies */

typedef struct dom {
    const mm_shape_ctx *c;
    size_t na, nb;
    const double *xa, *xb;
    mm_xform core;           /* A onto B for label 0 */
    mm_xform mv[MAX_DOMAINS + 1];
    int *la, *lb;            /* labels: 0 core, k > 0 domain k, -1 unset */
    double *pos;             /* A atoms placed on B's side, for the pairs */
    struct nbrs *nb_;        /* A's and B's neighbour lists */
    size_t nd;
} dom;

/* The median of w[0..n) (reordered): quickselect, deterministic. */
static double median(double *w, size_t n)
{
    size_t lo = 0, hi = n - 1, k = n / 2;
    while (lo < hi) {
        double piv = w[lo + (hi - lo) / 2];
        size_t i = lo, j = hi;
        while (i <= j) {
            while (w[i] < piv)
                i++;
            while (w[j] > piv)
                j--;
            if (i <= j) {
                double t = w[i];
                w[i] = w[j];
                w[j] = t;
                i++;
                if (j == 0)
                    break;
                j--;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            break;
    }
    return w[k];
}

/* Every point's neighbours within SMOOTH_R (CSR: idx[off[i]..off[i+1])). */
typedef struct nbrs {
    size_t n, *off, *idx;
    double *w, *out;   /* scratch of the smoothing */
} nbrs;

static void nbrs_free(nbrs *N)
{
    free(N->off);
    free(N->idx);
    free(N->w);
    free(N->out);
}

/* A cube's side: a little over SMOOTH_R, so that a neighbour within
 * SMOOTH_R is never two cubes away after rounding. */
static const double CUBE = 6.0 * 1.001;

/* Points binned in cubes of side CUBE (CSR: the points of cube c are
 * pt[start[c]..start[c + 1])), so that a neighbourhood is 27 cubes. */
typedef struct cubes {
    double lo[3];
    size_t dim[3], *start, *pt;
} cubes;

static size_t cube_coord(const cubes *G, const double *x, int k)
{
    double f = floor((x[k] - G->lo[k]) / CUBE);
    return f <= 0.0 ? 0 : f >= (double)(G->dim[k] - 1) ? G->dim[k] - 1 : (size_t)f;
}

static size_t cube_of(const cubes *G, const double *x)
{
    return (cube_coord(G, x, 0) * G->dim[1] + cube_coord(G, x, 1)) * G->dim[2] +
           cube_coord(G, x, 2);
}

/* 0 when built; 1 when the cubes would outnumber the points by far (a
 * sparse input: the caller uses the k-d tree); -1 out of memory. */
static int cubes_build(size_t n, const double *xyz, cubes *G)
{
    double hi[3] = {-INFINITY, -INFINITY, -INFINITY}, total = 1.0;
    for (int k = 0; k < 3; k++)
        G->lo[k] = INFINITY;
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++) {
            G->lo[k] = fmin(G->lo[k], xyz[3 * i + k]);
            hi[k] = fmax(hi[k], xyz[3 * i + k]);
        }
    for (int k = 0; k < 3; k++) {
        G->dim[k] = (size_t)floor((hi[k] - G->lo[k]) / CUBE) + 1;
        total *= (double)G->dim[k];
    }
    if (n == 0 || total > 8.0 * (double)n + 1024.0)
        return 1;
    size_t nc = (size_t)total;
    G->start = mm_calloc_array(nc + 1, sizeof *G->start);
    G->pt = mm_alloc_array(n, sizeof *G->pt);
    if (!G->start || !G->pt)
        return -1;
    for (size_t i = 0; i < n; i++)
        G->start[cube_of(G, xyz + 3 * i) + 1]++;
    for (size_t c = 0; c < nc; c++)
        G->start[c + 1] += G->start[c];
    for (size_t i = 0; i < n; i++)
        G->pt[G->start[cube_of(G, xyz + 3 * i)]++] = i;
    for (size_t c = nc; c > 0; c--)
        G->start[c] = G->start[c - 1];
    G->start[0] = 0;
    return 0;
}

/* Appends point i's neighbours within SMOOTH_R (d² <= SMOOTH_R², the k-d
 * tree's test, so the same set) to N->idx, growing it. */
static int cubes_query(const cubes *G, const double *xyz, size_t i, nbrs *N, size_t *used,
                       size_t *cap)
{
    const double *q = xyz + 3 * i, r2 = SMOOTH_R * SMOOTH_R;
    size_t c[3];
    for (int k = 0; k < 3; k++)
        c[k] = cube_coord(G, q, k);
    for (size_t x = c[0] ? c[0] - 1 : 0; x <= c[0] + 1 && x < G->dim[0]; x++)
        for (size_t y = c[1] ? c[1] - 1 : 0; y <= c[1] + 1 && y < G->dim[1]; y++)
            for (size_t z = c[2] ? c[2] - 1 : 0; z <= c[2] + 1 && z < G->dim[2]; z++) {
                size_t cube = (x * G->dim[1] + y) * G->dim[2] + z;
                for (size_t p = G->start[cube]; p < G->start[cube + 1]; p++) {
                    const double *b = xyz + 3 * G->pt[p];
                    double dx = q[0] - b[0], dy = q[1] - b[1], dz = q[2] - b[2];
                    if (dx * dx + dy * dy + dz * dz > r2)
                        continue;
                    if (*used == *cap) {
                        size_t *grown = mm_realloc_array(N->idx, 2 * *cap, sizeof *grown);
                        if (!grown)
                            return -1;
                        N->idx = grown;
                        *cap *= 2;
                    }
                    N->idx[(*used)++] = G->pt[p];
                }
            }
    return 0;
}

/* The neighbourhoods from the cubes; the order within one does not matter
 * (only its median is used), so no distance sort as the k-d tree's. */
static int nbrs_by_cubes(size_t n, const double *xyz, const cubes *G, nbrs *N, size_t cap,
                         mm_err *err)
{
    size_t used = 0;
    for (size_t i = 0; i < n; i++) {
        N->off[i] = used;
        if (cubes_query(G, xyz, i, N, &used, &cap))
            return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    }
    N->off[n] = used;
    return MM_OK;
}

static int nbrs_build(size_t n, const double *xyz, nbrs *N, mm_err *err)
{
    mm_kdtree *t = NULL;
    mm_kdtree_hits h = {0};
    cubes G = {{0, 0, 0}, {0, 0, 0}, NULL, NULL};
    size_t cap = 64 * n + 1, used = 0;
    N->n = n;
    N->off = mm_alloc_array(n + 1, sizeof *N->off);
    N->idx = mm_alloc_array(cap, sizeof *N->idx);
    N->w = mm_alloc_array(n + 1, sizeof *N->w);
    N->out = mm_alloc_array(n + 1, sizeof *N->out);
    int rc = N->off && N->idx && N->w && N->out ? MM_OK
                                               : mm_err_set(err, MM_ENOMEM, "match: out of memory");
    int sparse = rc == MM_OK ? cubes_build(n, xyz, &G) : 1;
    if (rc == MM_OK && sparse < 0)
        rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
    if (rc == MM_OK && sparse == 0) {
        rc = nbrs_by_cubes(n, xyz, &G, N, cap, err);
        free(G.start);
        free(G.pt);
        return rc;
    }
    free(G.start);
    free(G.pt);
    if (rc == MM_OK)
        rc = mm_kdtree_create(n, xyz, &t, err);
    for (size_t i = 0; i < n && rc == MM_OK; i++) {
        rc = mm_kdtree_radius(t, xyz + 3 * i, SMOOTH_R, &h, err);
        if (rc == MM_OK && used + h.n > cap) {
            size_t *grown = mm_realloc_array(N->idx, 2 * (used + h.n), sizeof *grown);
            if (!grown)
                rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
            else {
                N->idx = grown;
                cap = 2 * (used + h.n);
            }
        }
        N->off[i] = used;
        for (size_t q = 0; q < h.n && rc == MM_OK; q++)
            N->idx[used++] = h.idx[q];
    }
    N->off[n] = used;
    mm_kdtree_hits_free(&h);
    mm_kdtree_free(t);
    return rc;
}

/* d[i] := median of d over point i's neighbours. */
static void smooth(nbrs *N, double *d)
{
    for (size_t i = 0; i < N->n; i++) {
        size_t m = 0;
        for (size_t q = N->off[i]; q < N->off[i + 1]; q++)
            N->w[m++] = d[N->idx[q]];
        N->out[i] = m ? median(N->w, m) : d[i];
    }
    memcpy(d, N->out, N->n * sizeof *d);
}

/* The core motion: trimmed ICP of all of A from the matcher's transform,
 * keeping the better-fitting half, so the domains do not pull it. */
static int core_fit(dom *D, mm_err *err)
{
    mm_icp_opts io;
    mm_icp_opts_default(&io);
    io.keep_fraction = 0.5;
    mm_icp_result res;
    int rc = mm_align_icp(D->na, D->xa, D->nb, D->xb, D->c->tree_b, &D->c->xf,
                          &io, &res, err);
    if (rc == MM_OK)
        D->core = res.xf;
    return rc;
}

/* la[i] = -1 for the A atoms the core motion leaves far from B (smoothed),
 * else 0; returns the number of bad atoms in *nbad. */
static int mark_a(dom *D, size_t *nbad, mm_err *err)
{
    double *d = mm_alloc_array(D->na + 1, sizeof *d);
    if (!d)
        return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    for (size_t i = 0; i < D->na; i++) {
        double p[3], d2 = 0.0;
        mm_xform_apply(&D->core, D->xa + 3 * i, p);
        mm_kdtree_nearest(D->c->tree_b, p, &d2);
        d[i] = sqrt(d2);
    }
    smooth(&D->nb_[0], d);
    int rc = MM_OK;
    *nbad = 0;
    for (size_t i = 0; i < D->na && rc == MM_OK; i++) {
        D->la[i] = d[i] > BAD_A ? -1 : 0;
        *nbad += d[i] > BAD_A;
    }
    free(d);
    return rc;
}

/* lb[j] = -1 for the B atoms with no well-fitted A atom within LEFT_B. */
static int mark_b(dom *D, mm_err *err)
{
    size_t ng = 0;
    double *g = mm_alloc_array(D->na + 1, 3 * sizeof *g);
    mm_kdtree *t = NULL;
    if (!g)
        return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    for (size_t i = 0; i < D->na; i++)
        if (D->la[i] == 0)
            mm_xform_apply(&D->core, D->xa + 3 * i, g + 3 * ng++);
    double *d = mm_alloc_array(D->nb + 1, sizeof *d);
    int rc = !d ? mm_err_set(err, MM_ENOMEM, "match: out of memory")
                : ng ? mm_kdtree_create(ng, g, &t, err) : MM_OK;
    for (size_t j = 0; j < D->nb && rc == MM_OK; j++) {
        double d2 = 1e6;
        if (t)
            mm_kdtree_nearest(t, D->xb + 3 * j, &d2);
        d[j] = sqrt(d2);
    }
    if (rc == MM_OK)
        smooth(&D->nb_[1], d);
    for (size_t j = 0; j < D->nb && rc == MM_OK; j++)
        D->lb[j] = d[j] > LEFT_B ? -1 : 0;
    free(d);
    mm_kdtree_free(t);
    free(g);
    return rc;
}

/* Connected groups (links of LINK Å) of the unset B atoms: root[j] is the
 * group's lowest member, or (size_t)-1 for set atoms. */
static int group_b(dom *D, size_t *root, mm_err *err)
{
    mm_kdtree *t = NULL;
    mm_kdtree_hits h = {0};
    int rc = mm_kdtree_create(D->nb, D->xb, &t, err);
    for (size_t j = 0; j < D->nb; j++)
        root[j] = j;
    for (size_t j = 0; j < D->nb && rc == MM_OK; j++) {
        if (D->lb[j] != -1)
            continue;
        rc = mm_kdtree_radius(t, D->xb + 3 * j, LINK, &h, err);
        for (size_t q = 0; q < h.n && rc == MM_OK; q++)
            if (D->lb[h.idx[q]] == -1)
                mm_uf_union(root, j, h.idx[q]);
    }
    for (size_t j = 0; j < D->nb; j++)
        root[j] = D->lb[j] == -1 ? mm_uf_find(root, j) : (size_t)-1;
    mm_kdtree_hits_free(&h);
    mm_kdtree_free(t);
    return rc;
}

/* The unset A atoms: their coordinates (A's frame) and their spheres. */
typedef struct target {
    size_t n, *idx;
    double *xyz;
    mm_spheres *sph;
    mm_occgrid *occ;
    mm_kdtree *tree;
} target;

static void target_free(target *T)
{
    free(T->idx);
    free(T->xyz);
    mm_spheres_free(T->sph);
    mm_occgrid_free(T->occ);
    mm_kdtree_free(T->tree);
    memset(T, 0, sizeof *T);
}

static int target_build(const dom *D, target *T, mm_err *err)
{
    const mm_spheres *sa = D->c->s[0];
    size_t n = 0;
    for (size_t i = 0; i < D->na; i++)
        n += D->la[i] == -1;
    T->idx = mm_alloc_array(n + 1, sizeof *T->idx);
    T->xyz = mm_alloc_array(n + 1, 3 * sizeof *T->xyz);
    if (!T->idx || !T->xyz)
        return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    int rc = mm_spheres_create(n, &T->sph, err);
    for (size_t i = 0; i < D->na && rc == MM_OK; i++)
        if (D->la[i] == -1) {
            memcpy(T->xyz + 3 * T->n, sa->xyz + 3 * i, 3 * sizeof *T->xyz);
            memcpy(T->sph->xyz + 3 * T->n, sa->xyz + 3 * i, 3 * sizeof *T->xyz);
            T->sph->r[T->n] = sa->r[i];
            T->idx[T->n++] = i;
        }
    if (rc == MM_OK && n > 0)
        rc = mm_occgrid_create(T->sph, 0.0, 0.5, &T->occ, err);
    if (rc == MM_OK && n > 0)
        rc = mm_kdtree_create(n, T->xyz, &T->tree, err);
    return rc;
}

typedef struct cand {
    double score;
    mm_xform xf;     /* the group (B) onto A */
} cand;

/* Keeps the N_KEEP best-scoring candidates, best first. */
static void keep_cand(cand *best, size_t *nbest, double score,
                      const mm_xform *xf)
{
    if (*nbest == N_KEEP && score <= best[N_KEEP - 1].score)
        return;
    size_t k = *nbest < N_KEEP ? (*nbest)++ : N_KEEP - 1;
    while (k > 0 && best[k - 1].score < score) {
        best[k] = best[k - 1];
        k--;
    }
    best[k] = (cand){score, *xf};
}

static void centroid(size_t n, const double *xyz, double c[3])
{
    c[0] = c[1] = c[2] = 0.0;
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            c[k] += xyz[3 * i + k] / (double)n;
}

/* The inverse of a rigid motion (scale 1). */
static void invert(const mm_xform *x, mm_xform *y)
{
    y->scale = 1.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            y->R[3 * i + j] = x->R[3 * j + i];
    for (int i = 0; i < 3; i++)
        y->t[i] = -(y->R[3 * i] * x->t[0] + y->R[3 * i + 1] * x->t[1] +
                    y->R[3 * i + 2] * x->t[2]);
}

/* Where a group meets the core in B: up to N_HINGE of its atoms within
 * HINGE_R of a core atom of B, with that core atom carried back into A's
 * frame by the core motion.  A domain turns about its hinge, so a right
 * pose keeps these atoms near their anchors; a pose elsewhere in A's
 * leftover region (two touching domains there look alike) does not. */
typedef struct hinge {
    size_t n, qi[N_HINGE];
    double anchor[3 * N_HINGE];
} hinge;

static int hinge_build(const dom *D, size_t m, const double *q, hinge *H,
                       mm_err *err)
{
    size_t nc = 0, *ci = mm_alloc_array(D->nb + 1, sizeof *ci);
    double *cx = mm_alloc_array(D->nb + 1, 3 * sizeof *cx);
    mm_kdtree *t = NULL;
    mm_xform back;
    int rc = ci && cx ? MM_OK : mm_err_set(err, MM_ENOMEM, "match: out of memory");
    H->n = 0;
    for (size_t j = 0; j < D->nb && rc == MM_OK; j++)
        if (D->lb[j] == 0) {
            memcpy(cx + 3 * nc, D->xb + 3 * j, 3 * sizeof *cx);
            ci[nc++] = j;
        }
    if (rc == MM_OK && nc > 0)
        rc = mm_kdtree_create(nc, cx, &t, err);
    invert(&D->core, &back);
    size_t cnt = 0;
    for (size_t i = 0; i < m && t && rc == MM_OK; i++) {
        double d2 = 0.0;
        mm_kdtree_nearest(t, q + 3 * i, &d2);
        cnt += d2 <= HINGE_R * HINGE_R;
    }
    size_t stride = cnt / N_HINGE + 1, seen = 0;
    for (size_t i = 0; i < m && t && rc == MM_OK; i++) {
        double d2 = 0.0;
        long c = mm_kdtree_nearest(t, q + 3 * i, &d2);
        if (d2 > HINGE_R * HINGE_R || seen++ % stride || H->n == N_HINGE)
            continue;
        mm_xform_apply(&back, cx + 3 * (size_t)c, H->anchor + 3 * H->n);
        H->qi[H->n++] = i;
    }
    mm_kdtree_free(t);
    free(ci);
    free(cx);
    return rc;
}

/* Median distance of the hinge atoms, placed by xf, to their anchors. */
static double hinge_gap(const hinge *H, const double *q, const mm_xform *xf)
{
    double w[N_HINGE];
    if (H->n == 0)
        return 0.0;
    for (size_t k = 0; k < H->n; k++) {
        double p[3], d2 = 0.0;
        mm_xform_apply(xf, q + 3 * H->qi[k], p);
        for (int c = 0; c < 3; c++)
            d2 += (p[c] - H->anchor[3 * k + c]) * (p[c] - H->anchor[3 * k + c]);
        w[k] = sqrt(d2);
    }
    return median(w, H->n);
}

/* Samples rotations about the group's centroid times translations onto
 * strided target atoms; fills best[] with the top scores. */
static void sample(const target *T, const hinge *H, size_t m,
                   const double *q, cand *best, size_t *nbest)
{
    double qc[3], sub[3 * N_PTS];
    centroid(m, q, qc);
    size_t sq = m / N_PTS + 1, nq = (m + sq - 1) / sq;
    size_t st = T->n / N_PTS + 1;
    for (size_t i = 0; i < nq; i++)
        memcpy(sub + 3 * i, q + 3 * i * sq, sizeof sub[0] * 3);
    for (size_t r = 0; r < N_ROT; r++) {
        mm_xform xf;
        mm_shape_rotation_sample(r, N_ROT, xf.R);
        xf.scale = 1.0;
        for (size_t p = 0; p < T->n; p += st) {
            const double *tc = T->xyz + 3 * p;
            for (int k = 0; k < 3; k++)
                xf.t[k] = tc[k] - (xf.R[3 * k] * qc[0] + xf.R[3 * k + 1] * qc[1] +
                                   xf.R[3 * k + 2] * qc[2]);
            double ov = mm_occgrid_overlap(T->occ, &xf, nq, sub);
            keep_cand(best, nbest, ov - HINGE_S * hinge_gap(H, q, &xf), &xf);
        }
    }
}

/* The group's best pose onto the target: the sampled candidates refined by
 * trimmed ICP (90% kept, so nearly all of the group must land on A atoms),
 * the lowest trimmed RMSD plus HINGE_W times the hinge gap wins. */
static int place_group(const target *T, const hinge *H, size_t m,
                       const double *q, mm_xform *out, double *rmsd,
                       mm_err *err)
{
    cand best[N_KEEP];
    size_t nbest = 0;
    sample(T, H, m, q, best, &nbest);
    mm_icp_opts io;
    mm_icp_opts_default(&io);
    io.keep_fraction = 0.9;
    io.max_iter = 40;
    *rmsd = INFINITY;
    for (size_t k = 0; k < nbest; k++) {
        mm_icp_result res;
        int rc = mm_align_icp(m, q, T->n, T->xyz, T->tree, &best[k].xf, &io,
                              &res, err);
        if (rc != MM_OK)
            return rc;
        double score = res.rmsd + HINGE_W * hinge_gap(H, q, &res.xf);
        if (score < *rmsd) {
            *rmsd = score;
            *out = res.xf;
        }
    }
    return MM_OK;
}

/* Labels k the group's B atoms and the unset A atoms within CLAIM of the
 * placed group; its motion (A onto B) is the placement's inverse. */
static int claim(dom *D, const target *T, size_t m, const double *q,
                 const size_t *root, size_t g, const mm_xform *place,
                 mm_err *err)
{
    int k = (int)++D->nd;
    double *p = mm_alloc_array(m + 1, 3 * sizeof *p);
    mm_kdtree *t = NULL;
    if (!p)
        return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    mm_xform_apply_n(place, m, q, p);
    int rc = mm_kdtree_create(m, p, &t, err);
    for (size_t i = 0; i < T->n && rc == MM_OK; i++) {
        double d2 = 0.0;
        mm_kdtree_nearest(t, T->xyz + 3 * i, &d2);
        if (d2 <= CLAIM * CLAIM)
            D->la[T->idx[i]] = k;
    }
    for (size_t j = 0; j < D->nb; j++)
        if (root[j] == g)
            D->lb[j] = k;
    invert(place, &D->mv[k]);
    mm_kdtree_free(t);
    free(p);
    return rc;
}

typedef struct grp {
    size_t root, n;
} grp;

static int grp_cmp(const void *x, const void *y)
{
    const grp *a = x, *b = y;
    if (a->n != b->n)
        return a->n > b->n ? -1 : 1;
    return (a->root > b->root) - (a->root < b->root);
}

/* The groups of at least MIN_GROUP atoms, largest first, into g. */
static size_t list_groups(const dom *D, const size_t *root, size_t *cnt,
                          grp *g)
{
    size_t ng = 0;
    memset(cnt, 0, D->nb * sizeof *cnt);
    for (size_t j = 0; j < D->nb; j++)
        if (root[j] != (size_t)-1)
            cnt[root[j]]++;
    for (size_t j = 0; j < D->nb; j++)
        if (cnt[j] >= MIN_GROUP)
            g[ng++] = (grp){j, cnt[j]};
    qsort(g, ng, sizeof *g, grp_cmp);
    return ng < MAX_DOMAINS ? ng : MAX_DOMAINS;
}

/* Places every group in turn, each against the A atoms still unclaimed. */
static int place_all(dom *D, const size_t *root, size_t *cnt, grp *g,
                     double *q, mm_err *err)
{
    size_t ng = list_groups(D, root, cnt, g);
    int rc = MM_OK;
    for (size_t k = 0; k < ng && rc == MM_OK; k++) {
        target T = {0};
        size_t m = 0;
        for (size_t j = 0; j < D->nb; j++)
            if (root[j] == g[k].root)
                memcpy(q + 3 * m++, D->xb + 3 * j, 3 * sizeof *q);
        rc = target_build(D, &T, err);
        if (rc == MM_OK && T.n >= MIN_GROUP / 2) {
            mm_xform place;
            double rmsd;
            hinge H;
            rc = hinge_build(D, m, q, &H, err);
            if (rc == MM_OK)
                rc = place_group(&T, &H, m, q, &place, &rmsd, err);
            if (rc == MM_OK && isfinite(rmsd))
                rc = claim(D, &T, m, q, root, g[k].root, &place, err);
        }
        target_free(&T);
    }
    return rc;
}

/* Every B atom of the label the assignment left out goes to its nearest
 * A atom of the label (one A to many B; those A atoms' other partner is
 * theirs alone, so never many-to-many). */
static int pair_left_cols(const dom *D, const size_t *rows, size_t nr,
                          const size_t *cols, size_t nc, const double *p,
                          const long *r2c, mm_pairvec *out, mm_err *err)
{
    unsigned char *used = mm_calloc_array(nc, 1);
    if (!used)
        return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    for (size_t i = 0; i < nr; i++)
        used[r2c[i]] = 1;
    int rc = MM_OK;
    for (size_t j = 0; j < nc && rc == MM_OK; j++) {
        if (used[j])
            continue;
        const double *b = D->xb + 3 * cols[j];
        double bd = INFINITY;
        size_t bi = 0;
        for (size_t i = 0; i < nr; i++) {
            double dx = p[3 * i] - b[0], dy = p[3 * i + 1] - b[1],
                   dz = p[3 * i + 2] - b[2], d2 = dx * dx + dy * dy + dz * dz;
            if (d2 < bd) {
                bd = d2;
                bi = i;
            }
        }
        if (mm_pairvec_push(out, rows[bi], cols[j]))
            rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
    }
    free(used);
    return rc;
}

/* Pairs one label's A atoms (rows) with its B atoms (cols) by an
 * assignment on squared distances from the A atoms' placed positions; rows
 * left over (or all of them, past 4M cells) go to their nearest B atom of
 * the label. */
static int pair_label(const dom *D, const size_t *rows, size_t nr,
                      const size_t *cols, size_t nc, mm_pairvec *out,
                      mm_err *err)
{
    if (nr == 0 || nc == 0)
        return MM_OK;
    int dense = (double)nr * (double)nc <= 4.0e6;
    double *p = mm_alloc_array(nr, 3 * sizeof *p);
    double *cost = dense ? mm_alloc_array(nr * nc, sizeof *cost) : NULL;
    long *r2c = mm_alloc_array(nr, sizeof *r2c);
    int rc = p && r2c && (cost || !dense)
                 ? MM_OK : mm_err_set(err, MM_ENOMEM, "match: out of memory");
    for (size_t i = 0; i < nr && rc == MM_OK; i++) {
        memcpy(p + 3 * i, D->pos + 3 * rows[i], 3 * sizeof *p);
        r2c[i] = -1;
        for (size_t j = 0; j < nc && dense; j++) {
            const double *b = D->xb + 3 * cols[j];
            double dx = p[3 * i] - b[0], dy = p[3 * i + 1] - b[1], dz = p[3 * i + 2] - b[2];
            cost[i * nc + j] = dx * dx + dy * dy + dz * dz;
        }
    }
    if (rc == MM_OK && dense)
        rc = mm_lap_solve(nr, nc, cost, r2c, NULL, err);
    for (size_t i = 0; i < nr && rc == MM_OK; i++) {
        double bd = INFINITY;
        if (r2c[i] < 0)
            for (size_t j = 0; j < nc; j++) {
                const double *b = D->xb + 3 * cols[j];
                double dx = p[3 * i] - b[0], dy = p[3 * i + 1] - b[1],
                       dz = p[3 * i + 2] - b[2], d2 = dx * dx + dy * dy + dz * dz;
                if (d2 < bd) {
                    bd = d2;
                    r2c[i] = (long)j;
                }
            }
        if (mm_pairvec_push(out, rows[i], cols[r2c[i]]))
            rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
    }
    if (rc == MM_OK && nc > nr)
        rc = pair_left_cols(D, rows, nr, cols, nc, p, r2c, out, err);
    free(p);
    free(cost);
    free(r2c);
    return rc;
}

/* d[i] := smoothed distance from motion mv of the points xyz (N->n) to
 * the nearest of the points of tree. */
static void motion_dist(const mm_xform *mv, nbrs *N, const double *xyz,
                        const mm_kdtree *tree, double *d)
{
    for (size_t i = 0; i < N->n; i++) {
        double p[3], d2 = 1e6;
        mm_xform_apply(mv, xyz + 3 * i, p);
        if (tree)
            mm_kdtree_nearest(tree, p, &d2);
        d[i] = sqrt(d2);
    }
    smooth(N, d);
}

/* Labels every A atom by the motion that brings its neighbourhood closest
 * to B (smoothed); lab[i] = argmin over k of dist[k * na + i]. */
static void relabel_a(dom *D, double *dist)
{
    for (size_t k = 0; k <= D->nd; k++)
        motion_dist(&D->mv[k], &D->nb_[0], D->xa, D->c->tree_b,
                    dist + k * D->na);
    for (size_t i = 0; i < D->na; i++) {
        int best = 0;
        for (size_t k = 1; k <= D->nd; k++)
            if (dist[k * D->na + i] + CORE_BIAS * (best == 0) <
                dist[(size_t)best * D->na + i])
                best = (int)k;
        D->la[i] = best;
    }
}

/* Labels every B atom by the label of the nearest A atom placed by its own
 * motion (smoothed by the median over B's neighbourhood of that distance
 * per label), then refits each motion by trimmed ICP of its A atoms onto
 * its B atoms. */
static int relabel_b(dom *D, double *dist, double *buf, mm_err *err)
{
    int rc = MM_OK;
    for (size_t k = 0; k <= D->nd && rc == MM_OK; k++) {
        size_t m = 0;
        mm_kdtree *t = NULL;
        for (size_t i = 0; i < D->na; i++)
            if (D->la[i] == (int)k)
                mm_xform_apply(&D->mv[k], D->xa + 3 * i, buf + 3 * m++);
        rc = m ? mm_kdtree_create(m, buf, &t, err) : MM_OK;
        for (size_t j = 0; j < D->nb && rc == MM_OK; j++) {
            double d2 = 1e6;
            if (t)
                mm_kdtree_nearest(t, D->xb + 3 * j, &d2);
            dist[k * D->nb + j] = sqrt(d2);
        }
        mm_kdtree_free(t);
        if (rc == MM_OK)
            smooth(&D->nb_[1], dist + k * D->nb);
    }
    for (size_t j = 0; j < D->nb && rc == MM_OK; j++) {
        int best = 0;
        for (size_t k = 1; k <= D->nd; k++)
            if (dist[k * D->nb + j] < dist[(size_t)best * D->nb + j])
                best = (int)k;
        D->lb[j] = best;
    }
    return rc;
}

/* One motion's refit: trimmed ICP of its A atoms onto its B atoms. */
static int refit_motion(dom *D, int k, double *pa, double *pb, mm_err *err)
{
    size_t na = 0, nb = 0;
    for (size_t i = 0; i < D->na; i++)
        if (D->la[i] == k)
            memcpy(pa + 3 * na++, D->xa + 3 * i, 3 * sizeof *pa);
    for (size_t j = 0; j < D->nb; j++)
        if (D->lb[j] == k)
            memcpy(pb + 3 * nb++, D->xb + 3 * j, 3 * sizeof *pb);
    if (na < 3 || nb < 3)
        return MM_OK;
    mm_icp_opts io;
    mm_icp_opts_default(&io);
    io.keep_fraction = 0.9;
    io.max_iter = 30;
    mm_icp_result res;
    int rc = mm_align_icp(na, pa, nb, pb, NULL, &D->mv[k], &io, &res, err);
    if (rc == MM_OK)
        D->mv[k] = res.xf;
    return rc;
}

/* A few rounds of labelling both sides by the motions and refitting the
 * motions on the labels (k rigid motions by alternation), so the domain
 * boundaries follow the fits rather than the first guess. */
static int relabel(dom *D, mm_err *err)
{
    size_t n = D->na > D->nb ? D->na : D->nb;
    double *dist = mm_alloc_array((D->nd + 1) * n + 1, sizeof *dist);
    double *pa = mm_alloc_array(D->na + 1, 3 * sizeof *pa);
    double *pb = mm_alloc_array(D->nb + 1, 3 * sizeof *pb);
    int rc = dist && pa && pb ? MM_OK : mm_err_set(err, MM_ENOMEM, "match: out of memory");
    for (int it = 0; it < 3 && rc == MM_OK; it++) {
        relabel_a(D, dist);
        rc = relabel_b(D, dist, pa, err);
        for (size_t k = 1; k <= D->nd && rc == MM_OK; k++)
            rc = refit_motion(D, (int)k, pa, pb, err);
    }
    if (rc == MM_OK) {
        relabel_a(D, dist);
        rc = relabel_b(D, dist, pa, err);
    }
    free(dist);
    free(pa);
    free(pb);
    return rc;
}

/* Each A atom moves by the patch fit of its nearest seed of its label
 * within PATCH_R (else by the label's motion). */
static int place_atoms(const dom *D, const mm_kdtree *ta, const mm_xform *sx,
                       mm_kdtree_hits *h, double *pos, mm_err *err)
{
    int rc = MM_OK;
    for (size_t i = 0; i < D->na && rc == MM_OK; i++) {
        size_t best = (size_t)-1;
        double bd = INFINITY;
        rc = mm_kdtree_radius(ta, D->xa + 3 * i, PATCH_R, h, err);
        for (size_t q = 0; q < h->n; q++) {
            size_t j = h->idx[q];
            if (j % SEED_STRIDE == 0 && D->la[j] == D->la[i] && h->d2[q] < bd) {
                bd = h->d2[q];
                best = j / SEED_STRIDE;
            }
        }
        mm_xform_apply(best != (size_t)-1 ? &sx[best] : &D->mv[D->la[i]],
                       D->xa + 3 * i, pos + 3 * i);
    }
    return rc;
}

/* Per-atom positions on B's side: every SEED_STRIDE-th A atom seeds a patch
 * (its label's atoms within PATCH_R), refitted by trimmed ICP onto its
 * label's B atoms from the label's motion; each atom moves by the patch of
 * its nearest seed of the same label (domains bend a little inside, and
 * fitting them by pieces keeps neighbouring atoms paired to neighbours). */
static int local_fits(const dom *D, double *pos, mm_err *err)
{
    mm_kdtree *ta = NULL, *tb[MAX_DOMAINS + 1] = {0};
    mm_kdtree_hits h = {0};
    size_t ns = (D->na + SEED_STRIDE - 1) / SEED_STRIDE;
    mm_xform *sx = mm_alloc_array(ns + 1, sizeof *sx);
    double *pa = mm_alloc_array(D->na + 1, 3 * sizeof *pa);
    double *pb = mm_alloc_array(D->nb + 1, 3 * sizeof *pb);
    int rc = sx && pa && pb ? mm_kdtree_create(D->na, D->xa, &ta, err)
                            : mm_err_set(err, MM_ENOMEM, "match: out of memory");
    size_t nbk[MAX_DOMAINS + 1] = {0};
    for (size_t k = 0; k <= D->nd && rc == MM_OK; k++) {
        size_t m = 0;
        for (size_t j = 0; j < D->nb; j++)
            if (D->lb[j] == (int)k)
                m++;
        nbk[k] = m;
    }
    for (size_t s = 0; s < ns && rc == MM_OK; s++) {
        size_t seed = s * SEED_STRIDE, m = 0;
        int k = D->la[seed];
        sx[s] = D->mv[k];
        rc = mm_kdtree_radius(ta, D->xa + 3 * seed, PATCH_R, &h, err);
        for (size_t q = 0; q < h.n; q++)
            if (D->la[h.idx[q]] == k)
                memcpy(pa + 3 * m++, D->xa + 3 * h.idx[q], 3 * sizeof *pa);
        if (rc != MM_OK || m < 12 || nbk[k] < 12)
            continue;
        size_t nb = 0;
        for (size_t j = 0; j < D->nb; j++)
            if (D->lb[j] == k)
                memcpy(pb + 3 * nb++, D->xb + 3 * j, 3 * sizeof *pb);
        if (!tb[k])
            rc = mm_kdtree_create(nb, pb, &tb[k], err);
        mm_icp_opts io;
        mm_icp_opts_default(&io);
        io.keep_fraction = 0.8;
        io.max_iter = 20;
        mm_icp_result res;
        if (rc == MM_OK)
            rc = mm_align_icp(m, pa, nb, pb, tb[k], &D->mv[k], &io, &res, err);
        if (rc == MM_OK)
            sx[s] = res.xf;
    }
    if (rc == MM_OK)
        rc = place_atoms(D, ta, sx, &h, pos, err);
    for (size_t k = 0; k <= MAX_DOMAINS; k++)
        mm_kdtree_free(tb[k]);
    mm_kdtree_hits_free(&h);
    mm_kdtree_free(ta);
    free(sx);
    free(pa);
    free(pb);
    return rc;
}

/* Every label's pairs, in place of the refinement's. */
static int pair_all(dom *D, mm_pairvec *out, mm_err *err)
{
    size_t *rows = mm_alloc_array(D->na + 1, sizeof *rows);
    size_t *cols = mm_alloc_array(D->nb + 1, sizeof *cols);
    int rc = rows && cols ? MM_OK : mm_err_set(err, MM_ENOMEM, "match: out of memory");
    out->n = 0;
    for (int k = 0; k <= (int)D->nd && rc == MM_OK; k++) {
        size_t nr = 0, nc = 0;
        for (size_t i = 0; i < D->na; i++)
            if (D->la[i] == k)
                rows[nr++] = i;
        for (size_t j = 0; j < D->nb; j++)
            if (D->lb[j] == k)
                cols[nc++] = j;
        if (k > 0 && (nr == 0 || nc == 0)) {
            /* a domain with atoms on one side only joins the core */
            for (size_t i = 0; i < nr; i++)
                D->la[rows[i]] = 0;
            for (size_t j = 0; j < nc; j++)
                D->lb[cols[j]] = 0;
            k = -1;
            out->n = 0;
            continue;
        }
        rc = pair_label(D, rows, nr, cols, nc, out, err);
    }
    if (rc == MM_OK)
        mm_pairvec_sort(out);
    free(rows);
    free(cols);
    return rc;
}

static void part_set(mm_match_part *p, size_t atoms, const mm_xform *xf,
                     const mm_xform *core)
{
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    *p = (mm_match_part){.atoms = atoms, .xf = *xf, .same_residue = -1.0,
                         .angle = mm_align_rotation_angle(xf->R, I),
                         .angle_core = mm_align_rotation_angle(xf->R, core->R)};
}

/* The parts of the result: the labels that kept atoms, renumbered in
 * order, and A's atoms' parts (taken over from D->la). */
static void report_parts(dom *D, mm_match_result *r)
{
    int map[MAX_DOMAINS + 1];
    size_t cnt[MAX_DOMAINS + 1] = {0};
    for (size_t i = 0; i < D->na; i++)
        cnt[D->la[i]]++;
    r->n_parts = 0;
    for (size_t k = 0; k <= D->nd; k++) {
        map[k] = (int)r->n_parts;
        if (k == 0 || cnt[k] > 0)
            part_set(&r->parts[r->n_parts++], cnt[k], &D->mv[k], &D->mv[0]);
    }
    for (size_t i = 0; i < D->na; i++)
        D->la[i] = map[D->la[i]];
    r->part_of = D->la;
    D->la = NULL;
}

/* Labels, motions and pairs of the domains found (flex: none, all under
 * the core's patches), and the parts into r. */
static int pair_domains(dom *D, int flex, mm_match_result *r, mm_pairvec *out,
                        mm_err *err)
{
    D->mv[0] = D->core;
    for (size_t i = 0; i < D->na; i++)
        D->la[i] = D->la[i] < 0 || flex ? 0 : D->la[i];
    for (size_t j = 0; j < D->nb; j++)
        D->lb[j] = D->lb[j] < 0 || flex ? 0 : D->lb[j];
    int rc = flex ? MM_OK : relabel(D, err);
    if (rc == MM_OK && !(D->pos = mm_alloc_array(D->na, 3 * sizeof *D->pos)))
        rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
    if (rc == MM_OK)
        rc = local_fits(D, D->pos, err);
    if (rc == MM_OK)
        rc = pair_all(D, out, err);
    if (rc == MM_OK) {
        r->shape_domains = D->nd;
        report_parts(D, r);
    }
    return rc;
}

/* One part: everything under the refinement's motion. */
static void single_part(const mm_shape_ctx *c, mm_match_result *r)
{
    r->n_parts = 1;
    part_set(&r->parts[0], c->s[0]->n, &c->xf, &c->xf);
}

int mm_shape_domains(const mm_shape_ctx *c, mm_match_result *r, mm_pairvec *out,
                     mm_err *err)
{
    dom D = {.c = c, .na = c->s[0]->n, .nb = c->s[1]->n,
             .xa = c->s[0]->xyz, .xb = c->s[1]->xyz};
    size_t *root = NULL, *cnt = NULL, nbad = 0;
    grp *g = NULL;
    double *q = NULL;
    r->shape_domains = 0;
    single_part(c, r);
    if (c->o->scale || D.na < 4 * MIN_GROUP || D.nb < 4 * MIN_GROUP)
        return MM_OK;
    D.la = mm_alloc_array(D.na, sizeof *D.la);
    D.lb = mm_alloc_array(D.nb, sizeof *D.lb);
    root = mm_alloc_array(D.nb, sizeof *root);
    cnt = mm_alloc_array(D.nb, sizeof *cnt);
    g = mm_alloc_array(D.nb, sizeof *g);
    q = mm_alloc_array(D.nb, 3 * sizeof *q);
    nbrs nb[2] = {{0}};
    D.nb_ = nb;
    int rc = D.la && D.lb && root && cnt && g && q
                 ? nbrs_build(D.na, D.xa, &nb[0], err)
                 : mm_err_set(err, MM_ENOMEM, "match: out of memory");
    if (rc == MM_OK)
        rc = nbrs_build(D.nb, D.xb, &nb[1], err);
    if (rc == MM_OK)
        rc = core_fit(&D, err);
    if (rc == MM_OK)
        rc = mark_a(&D, &nbad, err);
    if (rc == MM_OK && nbad >= MIN_GROUP)
        rc = mark_b(&D, err);
    if (rc == MM_OK && nbad >= MIN_GROUP)
        rc = group_b(&D, root, err);
    if (rc == MM_OK && nbad >= MIN_GROUP)
        rc = place_all(&D, root, cnt, g, q, err);
    /* No domain, but no rigid copy either (a floppy NMR model): the
     * patches still pair each neighbourhood under its own fit. */
    int flex = rc == MM_OK && D.nd == 0 && c->overlap < OV_FLEX;
    if (rc == MM_OK && (D.nd > 0 || flex))
        rc = pair_domains(&D, flex, r, out, err);
    nbrs_free(&nb[0]);
    nbrs_free(&nb[1]);
    free(D.la);
    free(D.lb);
    free(D.pos);
    free(root);
    free(cnt);
    free(g);
    free(q);
    return rc;
}
