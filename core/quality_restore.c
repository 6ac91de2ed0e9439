/* Restoration of one morph frame by iterative projection (as SHAKE and
 * position-based dynamics do): each restraint in turn moves its atoms by
 * the smallest displacement (equal weights) that meets its target, in a
 * fixed order, sweep after sweep.  Every correction conserves the centroid
 * and, being a function of internal coordinates only, adds no net rotation,
 * so the frame stays on the interpolated path: restoration starts from the
 * interpolated frame and moves no farther than the restraints ask. */
#include "core/quality_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

/* Relief pairs: non-bonded heavy pairs near enough to matter, each with
 * its relief distance min(MM_QUALITY_RELIEF, its distance at A, at B). */
typedef struct relief {
    size_t (*p)[2];
    double *d0;
    size_t n;
} relief;

static double dist(const double *p, const double *q)
{
    double x = p[0] - q[0], y = p[1] - q[1], z = p[2] - q[2];
    return sqrt(x * x + y * y + z * z);
}

/* Moves p and q (each half the way) so that |q - p| becomes target;
 * returns the violation before the move.  With lower_only, only a pair
 * closer than target moves; soft scales the correction. */
static double project_pair(double *p, double *q, double target, int lower_only, double soft)
{
    double d[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (len < 1e-9 || (lower_only && len >= target))
        return 0;
    double f = 0.5 * soft * (len - target) / len;
    for (int k = 0; k < 3; k++) {
        p[k] += f * d[k];
        q[k] -= f * d[k];
    }
    return fabs(len - target);
}

static void cross(const double *u, const double *v, double *w)
{
    w[0] = u[1] * v[2] - u[2] * v[1];
    w[1] = u[2] * v[0] - u[0] * v[2];
    w[2] = u[0] * v[1] - u[1] * v[0];
}

/* One signed-volume restraint: the four atoms move along the volume's
 * gradient, 1.5 times the amount that meets target to first order
 * (over-relaxed as the distances). */
static double project_volume(double *x, const size_t *ix, double target)
{
    double *p[4] = {x + 3 * ix[0], x + 3 * ix[1], x + 3 * ix[2], x + 3 * ix[3]};
    double e1[3], e2[3], e3[3], g[4][3];
    for (int d = 0; d < 3; d++) {
        e1[d] = p[1][d] - p[0][d];
        e2[d] = p[2][d] - p[0][d];
        e3[d] = p[3][d] - p[0][d];
    }
    cross(e2, e3, g[1]);
    cross(e3, e1, g[2]);
    cross(e1, e2, g[3]);
    double v = e1[0] * g[1][0] + e1[1] * g[1][1] + e1[2] * g[1][2], norm = 0;
    for (int d = 0; d < 3; d++)
        g[0][d] = -(g[1][d] + g[2][d] + g[3][d]);
    for (int a = 0; a < 4; a++)
        norm += g[a][0] * g[a][0] + g[a][1] * g[a][1] + g[a][2] * g[a][2];
    if (norm < 1e-12)
        return 0;
    double lambda = 1.5 * (v - target) / norm;
    for (int a = 0; a < 4; a++)
        for (int d = 0; d < 3; d++)
            p[a][d] -= lambda * g[a][d];
    return fabs(v - target);
}

static int relief_build(const mm_quality_topo *q, const double *x, relief *r)
{
    double *d = NULL;
    size_t m = 0;
    free(r->p);
    free(r->d0);
    r->p = NULL;
    r->d0 = NULL;
    r->n = 0;
    if (mm_quality_pairs(q, x, MM_QUALITY_RELIEF + 0.5, &r->p, &d, &r->n))
        return -1;
    r->d0 = d;
    for (size_t k = 0; k < r->n; k++) {
        size_t i = r->p[k][0], j = r->p[k][1];
        double d0 = fmin(MM_QUALITY_RELIEF,
                         fmin(dist(q->a + 3 * i, q->a + 3 * j), dist(q->b + 3 * i, q->b + 3 * j)));
        if (d0 < 0.5)
            continue; /* copies of one atom (one-to-many pairs) start together */
        r->p[m][0] = i;
        r->p[m][1] = j;
        r->d0[m++] = d0;
    }
    r->n = m;
    return 0;
}

/* Over-relaxation of the distance corrections: Gauss–Seidel over coupled
 * bonds and angles converges slowly (a tau angle needed 400 plain sweeps);
 * moving each pair a little past its target speeds it several times. */
#define SOR 1.5

/* One sweep: relief, 1-3 distances, bonds, then the volumes twice
 * (planarity and chirality are the restraints that distance corrections
 * disturb most, bonds the ones that volume corrections disturb least; one
 * volume pass left ω 0.9° beyond the ends on AdK, two 0.19°); returns the
 * largest violation met (volumes in Å³ scaled by 0.1, about one Å³ per
 * 6° of ω). */
static double sweep(const mm_quality_topo *q, double t, const relief *r, double *x)
{
    double worst = 0;
    for (size_t k = 0; r && k < r->n; k++)
        worst = fmax(worst, project_pair(x + 3 * r->p[k][0], x + 3 * r->p[k][1], r->d0[k], 1, 0.5));
    for (size_t m = 0; m < q->na; m++)
        worst = fmax(worst, project_pair(x + 3 * q->ang[m][0], x + 3 * q->ang[m][2],
                                         (1 - t) * q->da[m] + t * q->db[m], 0, SOR));
    for (size_t b = 0; b < q->nb; b++)
        worst = fmax(worst, project_pair(x + 3 * q->bonds[b].i, x + 3 * q->bonds[b].j,
                                         (1 - t) * q->la[b] + t * q->lb[b], 0, SOR));
    for (int pass = 0; pass < 2; pass++)
        for (size_t m = 0; m < q->nv; m++)
            worst = fmax(worst, 0.1 * project_volume(x, q->vol[m], (1 - t) * q->va[m] + t * q->vb[m]));
    return worst;
}

int mm_quality_restore(const mm_quality_topo *q, double t, int sweeps, int relief_on, double *x,
                       mm_err *err)
{
    relief r = {NULL, NULL, 0};
    int rc = MM_OK, polish = sweeps / 4;
    /* the last quarter polishes the chemistry alone: the relief distance
     * (3 Å) leaves room above the clash distance (2.2 Å) for it */
    for (int s = 0; s < sweeps - polish; s++) {
        /* atoms move little within a few sweeps; the list's 0.5 Å margin covers it */
        if (relief_on && s % 25 == 0 && relief_build(q, x, &r)) {
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
            break;
        }
        if (sweep(q, t, relief_on ? &r : NULL, x) < 1e-3)
            break;
    }
    for (int s = 0; !rc && s < polish; s++)
        if (sweep(q, t, NULL, x) < 1e-3)
            break;
    free(r.p);
    free(r.d0);
    return rc;
}
