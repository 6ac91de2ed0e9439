#include "core/domains.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

#define NOGROUP ((size_t)-1)
#define DEG (180.0 / 3.14159265358979323846)

void mm_domains_opts_default(mm_domains_opts *o)
{
    o->window = 5;
    o->min_size = 20;
    o->min_segment = 5;
    o->max_domains = 5;
    o->min_ratio = 1.0;
}

void mm_domains_free(mm_domains_result *r)
{
    if (!r)
        return;
    free(r->first);
    free(r->res_of);
    free(r->label);
    free(r->hinge);
    free(r->rotvec);
    free(r->d);
    free(r);
}

/* Residues as index lists (CSR over the particles, backbone atoms only when
 * the residue has any), with each residue's chain number. */
typedef struct res_set {
    size_t n, nres;
    const double *a;
    double *b;            /* B superposed onto A */
    size_t *start, *atom; /* atom[start[r] .. start[r+1]) : residue r's backbone */
    size_t *chain;        /* nres */
    double *pa, *pb;      /* scratch, 3 * n */
} res_set;

static int cmp_size(const void *x, const void *y)
{
    size_t a = *(const size_t *)x, b = *(const size_t *)y;
    return (a > b) - (a < b);
}

static int is_backbone(const mm_atom *at)
{
    return !strcmp(at->name, "N") || !strcmp(at->name, "CA") || !strcmp(at->name, "C");
}

static size_t find_id(const size_t *ids, size_t u, size_t g)
{
    size_t lo = 0, hi = u;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (ids[mid] < g)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* Residue r's backbone atoms (all its atoms when it has none) as
 * rs->atom[rs->start[r] .. rs->start[r + 1]), and each residue's chain. */
static int fill_backbone(size_t n, const size_t *group, const mm_atom *atoms, const size_t *ids,
                         const unsigned char *hasbb, res_set *rs, const mm_domains_result *out)
{
    size_t u = rs->nres;
    for (size_t k = 0; k < n; k++)
        if (group[k] != NOGROUP) {
            size_t r = find_id(ids, u, group[k]);
            if (!hasbb[r] || is_backbone(&atoms[k]))
                rs->start[r + 1]++;
        }
    for (size_t r = 0; r < u; r++)
        rs->start[r + 1] += rs->start[r];
    size_t *fill = mm_alloc_array(u + 1, sizeof *fill);
    if (!fill)
        return -1;
    memcpy(fill, rs->start, u * sizeof *fill);
    for (size_t k = 0; k < n; k++)
        if (group[k] != NOGROUP) {
            size_t r = find_id(ids, u, group[k]);
            if (!hasbb[r] || is_backbone(&atoms[k]))
                rs->atom[fill[r]++] = k;
        }
    for (size_t r = 1; r < u; r++) {
        const char *c0 = atoms ? atoms[out->first[r - 1]].chain : "";
        const char *c1 = atoms ? atoms[out->first[r]].chain : "";
        rs->chain[r] = rs->chain[r - 1] + (strcmp(c0, c1) != 0);
    }
    free(fill);
    return 0;
}

/* The residue of every grouped particle and whether the residue has
 * backbone atoms; fills rs->start/atom/chain and out->first. */
static int build_residues(size_t n, const size_t *group, const mm_atom *atoms, res_set *rs,
                          mm_domains_result *out)
{
    size_t *ids = mm_alloc_array(n + 1, sizeof *ids), u = 0, m = 0;
    unsigned char *hasbb = NULL;
    if (!ids)
        return -1;
    for (size_t k = 0; k < n; k++)
        if (group[k] != NOGROUP)
            ids[m++] = group[k];
    qsort(ids, m, sizeof *ids, cmp_size);
    for (size_t k = 0; k < m; k++)
        if (!u || ids[k] != ids[u - 1])
            ids[u++] = ids[k];
    rs->nres = out->nres = u;
    rs->start = mm_calloc_array(u + 1, sizeof *rs->start);
    rs->atom = mm_alloc_array(n + 1, sizeof *rs->atom);
    rs->chain = mm_calloc_array(u + 1, sizeof *rs->chain);
    out->first = mm_alloc_array(u + 1, sizeof *out->first);
    out->res_of = mm_alloc_array(n + 1, sizeof *out->res_of);
    out->n = n;
    hasbb = mm_calloc_array(u + 1, 1);
    if (!rs->start || !rs->atom || !rs->chain || !out->first || !out->res_of || !hasbb) {
        free(ids);
        free(hasbb);
        return -1;
    }
    for (size_t r = 0; r < u; r++)
        out->first[r] = NOGROUP;
    for (size_t k = 0; k < n; k++) {
        out->res_of[k] = NOGROUP;
        if (group[k] == NOGROUP)
            continue;
        size_t r = find_id(ids, u, group[k]);
        out->res_of[k] = r;
        if (out->first[r] == NOGROUP)
            out->first[r] = k;
        if (atoms && is_backbone(&atoms[k]))
            hasbb[r] = 1;
    }
    int rc = fill_backbone(n, group, atoms, ids, hasbb, rs, out);
    free(ids);
    free(hasbb);
    return rc;
}

/* Fits the backbone atoms of the residues r with keep(r) (A onto B). */
typedef int (*res_pred)(const void *ctx, size_t r);

static int fit_residues(const res_set *rs, res_pred keep, const void *ctx, mm_xform *xf,
                        double *rmsd, size_t *count)
{
    size_t m = 0;
    for (size_t r = 0; r < rs->nres; r++)
        if (keep(ctx, r))
            for (size_t j = rs->start[r]; j < rs->start[r + 1]; j++) {
                memcpy(rs->pa + 3 * m, rs->a + 3 * rs->atom[j], 3 * sizeof *rs->pa);
                memcpy(rs->pb + 3 * m, rs->b + 3 * rs->atom[j], 3 * sizeof *rs->pb);
                m++;
            }
    mm_align_result fit;
    mm_xform_identity(xf);
    *rmsd = 0;
    if (count)
        *count = m;
    if (m < 3 || mm_align_fit(m, rs->pa, rs->pb, NULL, 0, &fit, NULL) != MM_OK)
        return -1;
    *xf = fit.xf;
    *rmsd = fit.rmsd_after;
    return 0;
}

typedef struct window_ctx {
    const res_set *rs;
    size_t lo, hi;
} window_ctx;

static int in_window(const void *ctx, size_t r)
{
    const window_ctx *w = ctx;
    return r >= w->lo && r <= w->hi && w->rs->chain[r] == w->rs->chain[(w->lo + w->hi) / 2];
}

static void rotation_vector(const double R[9], double v[3])
{
    double q[4];
    mm_align_rotation_to_quat(R, q);
    double vn = sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double ang = 2.0 * atan2(vn, q[0]) * DEG;
    for (int k = 0; k < 3; k++)
        v[k] = vn > 1e-12 ? q[k + 1] / vn * ang : 0.0;
}

/* The rotation vector of the window centred on each residue. */
static void window_rotations(const res_set *rs, size_t window, double *rv)
{
    size_t h = window / 2;
    for (size_t r = 0; r < rs->nres; r++) {
        size_t lo = r > h ? r - h : 0, hi = r + h < rs->nres ? r + h : rs->nres - 1;
        while (rs->chain[lo] != rs->chain[r])
            lo++;
        while (rs->chain[hi] != rs->chain[r])
            hi--;
        window_ctx w = {rs, lo, hi};
        mm_xform xf;
        double rmsd;
        if (fit_residues(rs, in_window, &w, &xf, &rmsd, NULL))
            mm_xform_identity(&xf);
        rotation_vector(xf.R, rv + 3 * r);
    }
}

static double d2(const double *p, const double *q)
{
    double x = p[0] - q[0], y = p[1] - q[1], z = p[2] - q[2];
    return x * x + y * y + z * z;
}

/* k-means of the rotation vectors; seeds: the vector farthest from the
 * mean, then repeatedly the one farthest from its nearest seed. */
static void kmeans(const double *v, size_t n, size_t k, int *label, double *mean)
{
    double c[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++)
        for (int d = 0; d < 3; d++)
            c[d] += v[3 * i + d] / (double)n;
    for (size_t s = 0; s < k; s++) {
        size_t best = 0;
        double bd = -1;
        for (size_t i = 0; i < n; i++) {
            double near = s ? INFINITY : d2(v + 3 * i, c);
            for (size_t j = 0; j < s; j++)
                near = fmin(near, d2(v + 3 * i, mean + 3 * j));
            if (near > bd)
                bd = near, best = i;
        }
        memcpy(mean + 3 * s, v + 3 * best, 3 * sizeof *mean);
    }
    for (int it = 0; it < 200; it++) {
        int changed = 0;
        for (size_t i = 0; i < n; i++) {
            int b = 0;
            for (size_t j = 1; j < k; j++)
                if (d2(v + 3 * i, mean + 3 * j) < d2(v + 3 * i, mean + 3 * (size_t)b))
                    b = (int)j;
            changed |= it == 0 || label[i] != b;
            label[i] = b;
        }
        if (!changed)
            break;
        for (size_t j = 0; j < k; j++) {
            double s[3] = {0, 0, 0};
            size_t m = 0;
            for (size_t i = 0; i < n; i++)
                if (label[i] == (int)j) {
                    for (int d = 0; d < 3; d++)
                        s[d] += v[3 * i + d];
                    m++;
                }
            for (int d = 0; m && d < 3; d++)
                mean[3 * j + d] = s[d] / (double)m;
        }
    }
}

/* The shortest run of one label along a chain that is shorter than min and
 * has a neighbour run in its chain; returns 0 when there is none. */
static int short_run(const res_set *rs, const int *label, size_t min, size_t *lo, size_t *hi)
{
    size_t best = 0, found = 0;
    for (size_t r = 0; r < rs->nres;) {
        size_t e = r;
        while (e + 1 < rs->nres && label[e + 1] == label[r] && rs->chain[e + 1] == rs->chain[r])
            e++;
        int left = r > 0 && rs->chain[r - 1] == rs->chain[r];
        int right = e + 1 < rs->nres && rs->chain[e + 1] == rs->chain[r];
        if (e - r + 1 < min && (left || right) && (!found || e - r + 1 < best)) {
            best = e - r + 1, found = 1;
            *lo = r, *hi = e;
        }
        r = e + 1;
    }
    return (int)found;
}

/* Runs shorter than min join the neighbouring run whose cluster mean is
 * nearest to the run's mean rotation vector. */
static void smooth(const res_set *rs, const double *rv, const double *mean, size_t min,
                   int *label)
{
    size_t lo, hi;
    for (size_t pass = 0; pass < rs->nres && short_run(rs, label, min, &lo, &hi); pass++) {
        double c[3] = {0, 0, 0};
        for (size_t r = lo; r <= hi; r++)
            for (int d = 0; d < 3; d++)
                c[d] += rv[3 * r + d] / (double)(hi - lo + 1);
        int left = lo > 0 && rs->chain[lo - 1] == rs->chain[lo] ? label[lo - 1] : -1;
        int right = hi + 1 < rs->nres && rs->chain[hi + 1] == rs->chain[hi] ? label[hi + 1] : -1;
        int to = left;
        if (to < 0 || (right >= 0 && d2(c, mean + 3 * right) < d2(c, mean + 3 * left)))
            to = right;
        for (size_t r = lo; r <= hi; r++)
            label[r] = to;
    }
}

/* Renumbers labels 0.. in order of first appearance; returns the count. */
static size_t compact(int *label, size_t n, size_t k)
{
    int map[64];
    size_t u = 0;
    for (size_t j = 0; j < k && j < 64; j++)
        map[j] = -1;
    for (size_t i = 0; i < n; i++) {
        if (map[label[i]] < 0)
            map[label[i]] = (int)u++;
        label[i] = map[label[i]];
    }
    return u;
}

typedef struct label_ctx {
    const int *label;
    int want;
} label_ctx;

static int has_label(const void *ctx, size_t r)
{
    const label_ctx *c = ctx;
    return c->label[r] == c->want;
}

/* The inverse of a rigid (unscaled) motion. */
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

/* RMS displacement of domain j's backbone under its motion relative to i. */
static double inter_motion(const res_set *rs, const int *label, const mm_domain *di,
                           const mm_domain *dj, int j)
{
    mm_xform inv, rel;
    xform_inverse(&di->xf, &inv);
    mm_xform_compose(&inv, &dj->xf, &rel);
    double s = 0, p[3];
    size_t m = 0;
    for (size_t r = 0; r < rs->nres; r++)
        if (label[r] == j)
            for (size_t q = rs->start[r]; q < rs->start[r + 1]; q++, m++) {
                mm_xform_apply(&rel, rs->a + 3 * rs->atom[q], p);
                s += d2(p, rs->a + 3 * rs->atom[q]);
            }
    return m ? sqrt(s / (double)m) : 0;
}

/* Fits every domain; returns 1 when the clustering passes the size and
 * motion-ratio rules. */
static int accept(const res_set *rs, const int *label, size_t k, const mm_domains_opts *o,
                  mm_domain *d)
{
    size_t *cnt = calloc(k, sizeof *cnt);
    int ok = cnt != NULL;
    for (size_t j = 0; ok && j < k; j++) {
        label_ctx c = {label, (int)j};
        d[j].nres = 0;
        for (size_t r = 0; r < rs->nres; r++)
            d[j].nres += label[r] == (int)j;
        ok = d[j].nres >= o->min_size &&
             !fit_residues(rs, has_label, &c, &d[j].xf, &d[j].rmsd, &cnt[j]);
    }
    for (size_t i = 0; ok && i < k; i++)
        for (size_t j = 0; ok && j < k; j++) {
            if (i == j)
                continue;
            double intra = sqrt((d[i].rmsd * d[i].rmsd * (double)cnt[i] +
                                 d[j].rmsd * d[j].rmsd * (double)cnt[j]) /
                                (double)(cnt[i] + cnt[j]));
            ok = inter_motion(rs, label, &d[i], &d[j], (int)j) >= o->min_ratio * intra;
        }
    free(cnt);
    return ok;
}

/* Solves M x = y (3×3, Cramer); returns -1 when M is singular. */
static int solve3(const double M[9], const double y[3], double x[3])
{
    double det = M[0] * (M[4] * M[8] - M[5] * M[7]) - M[1] * (M[3] * M[8] - M[5] * M[6]) +
                 M[2] * (M[3] * M[7] - M[4] * M[6]);
    if (fabs(det) < 1e-12)
        return -1;
    for (int c = 0; c < 3; c++) {
        double T[9];
        memcpy(T, M, sizeof T);
        for (int r = 0; r < 3; r++)
            T[3 * r + c] = y[r];
        x[c] = (T[0] * (T[4] * T[8] - T[5] * T[7]) - T[1] * (T[3] * T[8] - T[5] * T[6]) +
                T[2] * (T[3] * T[7] - T[4] * T[6])) / det;
    }
    return 0;
}

/* A point p of the axis satisfies R p + t = p + shift·u, that is
 * (I − R) p = t⊥; adding u uᵀ pins p·u to near·u, the point nearest near. */
void mm_domains_screw(const mm_xform *xf, const double near[3], double *angle, double axis[3],
                      double point[3], double *shift)
{
    double q[4];
    mm_align_rotation_to_quat(xf->R, q);
    double vn = sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double tn = sqrt(xf->t[0] * xf->t[0] + xf->t[1] * xf->t[1] + xf->t[2] * xf->t[2]);
    *angle = 2.0 * atan2(vn, q[0]) * DEG;
    memcpy(point, near, 3 * sizeof *point);
    if (vn < 1e-9) {
        for (int k = 0; k < 3; k++)
            axis[k] = tn > 0 ? xf->t[k] / tn : (k == 2);
        *shift = tn;
        return;
    }
    for (int k = 0; k < 3; k++)
        axis[k] = q[k + 1] / vn;
    *shift = xf->t[0] * axis[0] + xf->t[1] * axis[1] + xf->t[2] * axis[2];
    double M[9], y[3], un = near[0] * axis[0] + near[1] * axis[1] + near[2] * axis[2];
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++)
            M[3 * r + c] = (r == c) - xf->R[3 * r + c] + axis[r] * axis[c];
        y[r] = xf->t[r] - *shift * axis[r] + axis[r] * un;
    }
    if (solve3(M, y, point))
        memcpy(point, near, 3 * sizeof *point);
}

/* Each domain's mean rotation vector and RMS spread about it. */
static void domain_spread(const double *rv, const int *label, size_t nres, size_t k,
                          double *mean, double *spread)
{
    for (size_t j = 0; j < k; j++) {
        size_t m = 0;
        double s = 0;
        mean[3 * j] = mean[3 * j + 1] = mean[3 * j + 2] = 0;
        for (size_t r = 0; r < nres; r++)
            if (label[r] == (int)j) {
                for (int d = 0; d < 3; d++)
                    mean[3 * j + d] += rv[3 * r + d];
                m++;
            }
        for (int d = 0; m && d < 3; d++)
            mean[3 * j + d] /= (double)m;
        for (size_t r = 0; r < nres; r++)
            if (label[r] == (int)j)
                s += d2(rv + 3 * r, mean + 3 * j);
        spread[j] = m ? sqrt(s / (double)m) : 0;
    }
}

/* Bending residues around each change of domain along a chain. */
static void find_hinges(const res_set *rs, const mm_domains_opts *o, mm_domains_result *res)
{
    double mean[3 * 64], spread[64];
    size_t h = o->window / 2 + 1, n = rs->nres;
    domain_spread(res->rotvec, res->label, n, res->ndomains, mean, spread);
    for (size_t r = 0; r + 1 < n; r++) {
        if (res->label[r] == res->label[r + 1] || rs->chain[r] != rs->chain[r + 1])
            continue;
        res->hinge[r] = res->hinge[r + 1] = 1;
        size_t lo = r + 1 > h ? r + 1 - h : 0, hi = r + h < n ? r + h : n - 1;
        for (size_t q = lo; q <= hi; q++) {
            int l = res->label[q];
            if (rs->chain[q] == rs->chain[r] &&
                sqrt(d2(res->rotvec + 3 * q, mean + 3 * l)) > 2.0 * spread[l])
                res->hinge[q] = 1;
        }
    }
}

static int always(const void *ctx, size_t r)
{
    (void)ctx;
    (void)r;
    return 1;
}

/* B superposed onto A on every residue's backbone (rs->b filled). */
static int superpose_b(res_set *rs, const double *a, const double *b, mm_xform *global)
{
    double rmsd;
    rs->a = b;
    rs->b = (double *)a;
    int rc = fit_residues(rs, always, NULL, global, &rmsd, NULL);
    rs->a = a;
    rs->b = rs->pa + 3 * rs->n;
    mm_xform_apply_n(global, rs->n, b, rs->b);
    return rc;
}

/* The largest k whose clustering passes; labels and domains into res. */
static int cluster(const res_set *rs, const mm_domains_opts *o, mm_domains_result *res)
{
    size_t n = rs->nres, kmax = o->max_domains < 64 ? o->max_domains : 63;
    int *lab = mm_alloc_array(n, sizeof *lab);
    double mean[3 * 64];
    mm_domain d[64];
    if (!lab || !(res->d = calloc(kmax + 1, sizeof *res->d)))
        return free(lab), -1;
    res->ndomains = 1;
    memset(res->label, 0, n * sizeof *res->label);
    for (size_t k = 2; k <= kmax && k <= n; k++) {
        kmeans(res->rotvec, n, k, lab, mean);
        smooth(rs, res->rotvec, mean, o->min_segment, lab);
        size_t kk = compact(lab, n, k);
        if (kk < 2 || kk <= res->ndomains || !accept(rs, lab, kk, o, d))
            continue;
        memcpy(res->label, lab, n * sizeof *lab);
        memcpy(res->d, d, kk * sizeof *d);
        res->ndomains = kk;
    }
    if (res->ndomains == 1) {
        label_ctx c = {res->label, 0};
        res->d[0].nres = n;
        fit_residues(rs, has_label, &c, &res->d[0].xf, &res->d[0].rmsd, NULL);
    }
    free(lab);
    return 0;
}

/* Screw parameters of every domain relative to the largest. */
static void screws(const res_set *rs, mm_domains_result *res)
{
    for (size_t j = 1; j < res->ndomains; j++)
        if (res->d[j].nres > res->d[res->fixed].nres)
            res->fixed = j;
    mm_xform inv, rel;
    xform_inverse(&res->d[res->fixed].xf, &inv);
    for (size_t j = 0; j < res->ndomains; j++) {
        double c[3] = {0, 0, 0};
        size_t m = 0;
        for (size_t r = 0; r < rs->nres; r++)
            if (res->label[r] == (int)j)
                for (size_t q = rs->start[r]; q < rs->start[r + 1]; q++, m++)
                    for (int k = 0; k < 3; k++)
                        c[k] += rs->a[3 * rs->atom[q] + k];
        for (int k = 0; m && k < 3; k++)
            c[k] /= (double)m;
        mm_xform_compose(&inv, &res->d[j].xf, &rel);
        mm_domain *dj = &res->d[j];
        mm_domains_screw(&rel, c, &dj->angle, dj->axis, dj->point, &dj->shift);
    }
}

int mm_domains_find(size_t n, const double *a, const double *b, const size_t *group,
                    const mm_atom *atoms, const mm_domains_opts *o, mm_domains_result **out,
                    mm_err *err)
{
    mm_domains_opts def;
    if (!o)
        mm_domains_opts_default(&def), o = &def;
    res_set rs;
    memset(&rs, 0, sizeof rs);
    rs.n = n;
    rs.a = a;
    mm_domains_result *res = calloc(1, sizeof *res);
    int rc = MM_OK;
    if (!res || build_residues(n, group, atoms, &rs, res) ||
        !(rs.pa = mm_alloc_array(n + 1, 9 * sizeof *rs.pa))) {
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        goto fail;
    }
    rs.pb = rs.pa + 6 * n;
    if (rs.nres < 3 || superpose_b(&rs, a, b, &res->global)) {
        rc = mm_err_set(err, MM_EINVAL, "domains need at least 3 residues with 3 atoms");
        goto fail;
    }
    res->label = mm_calloc_array(rs.nres, sizeof *res->label);
    res->hinge = mm_calloc_array(rs.nres, 1);
    res->rotvec = mm_alloc_array(rs.nres, 3 * sizeof *res->rotvec);
    if (!res->label || !res->hinge || !res->rotvec) {
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        goto fail;
    }
    window_rotations(&rs, o->window, res->rotvec);
    if (cluster(&rs, o, res)) {
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        goto fail;
    }
    screws(&rs, res);
    find_hinges(&rs, o, res);
    *out = res;
    res = NULL;
fail:
    mm_domains_free(res);
    free(rs.start);
    free(rs.atom);
    free(rs.chain);
    free(rs.pa);
    return rc;
}
