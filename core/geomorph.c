#include "core/geomorph.h"

#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

void mm_geomorph_result_free(mm_geomorph_result *r)
{
    if (!r)
        return;
    free(r->xyz);
    free(r->r);
    free(r->lambda);
    free(r->level);
    free(r);
}

size_t mm_geomorph_start_level(const mm_hierarchy *h, size_t max_spheres)
{
    for (size_t k = 0; k < h->nlevels; k++)
        if (h->count[k] <= max_spheres)
            return k;
    return h->nlevels - 1;
}

/* Every particle's ancestor spheres at levels 0 .. L of both sides: A's as
 * they are, B's brought into A's frame.  Level j of particle p is entry
 * j * n + p. */
typedef struct chains {
    size_t n, L;
    double *ca, *ra, *cb, *rb;
} chains;

static void chains_free(chains *c)
{
    free(c->ca);
    free(c->ra);
    free(c->cb);
    free(c->rb);
}

static void inverse_apply(const mm_xform *xf, const double *p, double *out)
{
    double d[3] = {p[0] - xf->t[0], p[1] - xf->t[1], p[2] - xf->t[2]};
    for (int r = 0; r < 3; r++)
        out[r] = (xf->R[r] * d[0] + xf->R[3 + r] * d[1] + xf->R[6 + r] * d[2]) / xf->scale;
}

static int chains_build(const mm_geomorph_input *in, chains *c, mm_err *err)
{
    size_t n = in->npairs, L = in->start_level, m = mm_size_mul(L + 1, n);
    memset(c, 0, sizeof *c);
    c->n = n;
    c->L = L;
    c->ca = mm_alloc_array(m, 3 * sizeof *c->ca);
    c->cb = mm_alloc_array(m, 3 * sizeof *c->cb);
    c->ra = mm_alloc_array(m, sizeof *c->ra);
    c->rb = mm_alloc_array(m, sizeof *c->rb);
    if (!c->ca || !c->cb || !c->ra || !c->rb)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t p = 0; p < n; p++) {
        size_t a = in->pairs[p].a, b = in->pairs[p].b, kb = 0;
        if (a >= in->ha->count[0] || b >= in->hb->count[0])
            return mm_err_set(err, MM_EINVAL, "pair %zu (%zu, %zu) is out of range", p, a, b);
        for (size_t j = 0; j <= L; j++) {
            if (j > 0) {
                a = in->ha->level[j - 1][a].parent;
                if (kb + 1 < in->hb->nlevels)
                    b = in->hb->level[kb++][b].parent;
            }
            const mm_hnode *na = &in->ha->level[j][a], *nb = &in->hb->level[kb][b];
            memcpy(c->ca + 3 * (j * n + p), na->c, 3 * sizeof *c->ca);
            inverse_apply(&in->xf, nb->c, c->cb + 3 * (j * n + p));
            c->ra[j * n + p] = na->r;
            c->rb[j * n + p] = nb->r;
        }
    }
    return MM_OK;
}

/* S_j(t) of particle p at frame f (see the header). */
static void sphere_at(const mm_geomorph_input *in, const chains *c, const mm_xform *g, size_t j,
                      size_t p, size_t f, double t, double *x, double *r)
{
    size_t e = j * c->n + p;
    *r = (1 - t) * c->ra[e] + t * c->rb[e];
    if (j == 0) {
        memcpy(x, in->xyz0 + 3 * (f * c->n + p), 3 * sizeof *x);
        return;
    }
    if (f == 0) {
        memcpy(x, c->ca + 3 * e, 3 * sizeof *x);
        return;
    }
    double m[3];
    for (int d = 0; d < 3; d++)
        m[d] = (1 - t) * c->ca[3 * e + d] + t * c->cb[3 * e + d];
    mm_xform_apply(g, m, x);
}

static void one_frame(const mm_geomorph_input *in, const chains *c, size_t f,
                      mm_geomorph_result *res)
{
    size_t F = in->frames, n = c->n, L = c->L;
    /* λ = L (F − 1 − f) / (F − 1) in integers, so k, u and the level index
     * are exact. */
    size_t num = L * (F - 1 - f), den = F - 1, k = num / den, rem = num % den;
    double t = (double)f / (double)den, u = (double)rem / (double)den;
    mm_xform g;
    mm_align_xform_lerp(&in->xf, in->pivot, t, &g);
    res->lambda[f] = (double)num / (double)den;
    res->level[f] = k + (rem != 0);
    for (size_t p = 0; p < n; p++) {
        double *x = res->xyz + 3 * (f * n + p), *r = res->r + f * n + p, y[3], ry;
        sphere_at(in, c, &g, k, p, f, t, x, r);
        if (rem == 0)
            continue;
        sphere_at(in, c, &g, k + 1, p, f, t, y, &ry);
        for (int d = 0; d < 3; d++)
            x[d] = (1 - u) * x[d] + u * y[d];
        *r = (1 - u) * *r + u * ry;
    }
}

int mm_geomorph_run(const mm_geomorph_input *in, mm_geomorph_result **out, mm_err *err)
{
    if (in->frames < 2)
        return mm_err_set(err, MM_EINVAL, "a morph needs at least 2 frames");
    if (!in->ha || !in->hb || in->start_level >= in->ha->nlevels)
        return mm_err_set(err, MM_EINVAL, "start level %zu is beyond A's %zu levels",
                          in->start_level, in->ha ? in->ha->nlevels : 0);
    size_t F = in->frames, n = in->npairs;
    chains c;
    mm_geomorph_result *res = calloc(1, sizeof *res);
    int rc = res ? chains_build(in, &c, err) : mm_err_set(err, MM_ENOMEM, "out of memory");
    if (!rc) {
        res->frames = F;
        res->npairs = in->npairs;
        res->start_level = in->start_level;
        res->start_spheres = in->ha->count[in->start_level];
        res->xyz = mm_alloc_array(mm_size_mul(F, n), 3 * sizeof *res->xyz);
        res->r = mm_alloc_array(mm_size_mul(F, n), sizeof *res->r);
        res->lambda = mm_alloc_array(F, sizeof *res->lambda);
        res->level = mm_alloc_array(F, sizeof *res->level);
        if (!res->xyz || !res->r || !res->lambda || !res->level)
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    for (size_t f = 0; !rc && f < F; f++)
        one_frame(in, &c, f, res);
    if (res)
        chains_free(&c);
    if (rc) {
        mm_geomorph_result_free(res);
        return rc;
    }
    *out = res;
    return MM_OK;
}
