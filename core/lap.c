/* core/lap.c — dense rectangular LAP by shortest augmenting paths.
 *
 * Crouse (2016), "On implementing 2D rectangular assignment algorithms",
 * algorithm with nr <= nc (the caller's matrix is transposed otherwise).
 * Every quantity that the textbook algorithm keeps as one real number (edge
 * cost, dual variables u and v, path lengths) is kept here as a pair
 * (k, c) compared lexicographically: k counts forbidden edges and c sums the
 * finite costs.  The pairs form an ordered abelian group, which is all the
 * shortest-path argument needs, so the result minimises first the number of
 * forbidden edges in a complete assignment (that is, maximises the feasible
 * pairs) and then the finite cost.  k stays an exact integer.
 */
#include "core/lap.h"

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

typedef struct lap_work {
    size_t nr, nc;
    const double *cost;        /* nr × nc, nr <= nc */
    double *uc, *vc, *spc;     /* finite parts of u, v, path lengths */
    long *uk, *vk, *spk;       /* forbidden-edge counts of the same */
    long *path, *col4row, *row4col;
    size_t *remaining;
    unsigned char *sr, *sc;
} lap_work;

/* (ak, ac) < (bk, bc) in lexicographic order. */
static int lex_less(long ak, double ac, long bk, double bc)
{
    return ak < bk || (ak == bk && ac < bc);
}

static void work_free(lap_work *w)
{
    free(w->uc); free(w->vc); free(w->spc);
    free(w->uk); free(w->vk); free(w->spk);
    free(w->path); free(w->col4row); free(w->row4col);
    free(w->remaining); free(w->sr); free(w->sc);
}

static int work_alloc(lap_work *w, size_t nr, size_t nc, const double *cost)
{
    memset(w, 0, sizeof *w);
    w->nr = nr;
    w->nc = nc;
    w->cost = cost;
    w->uc = mm_calloc_array(nr, sizeof *w->uc);
    w->uk = mm_calloc_array(nr, sizeof *w->uk);
    w->col4row = mm_alloc_array(nr, sizeof *w->col4row);
    w->sr = mm_calloc_array(nr, 1);
    w->vc = mm_calloc_array(nc, sizeof *w->vc);
    w->vk = mm_calloc_array(nc, sizeof *w->vk);
    w->spc = mm_alloc_array(nc, sizeof *w->spc);
    w->spk = mm_alloc_array(nc, sizeof *w->spk);
    w->path = mm_alloc_array(nc, sizeof *w->path);
    w->row4col = mm_alloc_array(nc, sizeof *w->row4col);
    w->remaining = mm_alloc_array(nc, sizeof *w->remaining);
    w->sc = mm_calloc_array(nc, 1);
    if (!w->uc || !w->uk || !w->col4row || !w->sr || !w->vc || !w->vk ||
        !w->spc || !w->spk || !w->path || !w->row4col || !w->remaining ||
        !w->sc) {
        work_free(w);
        return MM_ENOMEM;
    }
    for (size_t i = 0; i < nr; i++)
        w->col4row[i] = -1;
    for (size_t j = 0; j < nc; j++)
        w->row4col[j] = -1;
    return MM_OK;
}

/* Relaxes every remaining column from row i and returns the position (in
 * remaining[]) of the closest one; an unassigned column wins a tie. */
static size_t relax_row(lap_work *w, size_t i, size_t nrem, long mink,
                        double minc)
{
    const double *row = w->cost + i * w->nc;
    long lowk = LONG_MAX;
    double lowc = INFINITY;
    size_t best = 0;
    for (size_t it = 0; it < nrem; it++) {
        size_t j = w->remaining[it];
        double cij = row[j];
        long kij = 0;
        if (cij == INFINITY) {
            kij = 1;
            cij = 0.0;
        }
        long rk = mink + kij - w->uk[i] - w->vk[j];
        double rc = minc + cij - w->uc[i] - w->vc[j];
        if (lex_less(rk, rc, w->spk[j], w->spc[j])) {
            w->path[j] = (long)i;
            w->spk[j] = rk;
            w->spc[j] = rc;
        }
        if (lex_less(w->spk[j], w->spc[j], lowk, lowc) ||
            (w->spk[j] == lowk && w->spc[j] == lowc && w->row4col[j] < 0)) {
            lowk = w->spk[j];
            lowc = w->spc[j];
            best = it;
        }
    }
    return best;
}

/* Dijkstra from free row `start` over reduced costs until it reaches a free
 * column; returns that sink and the path length in (*mink, *minc).  Every
 * edge exists (forbidden ones cost (1, 0)), so a sink is always found. */
static size_t augmenting_path(lap_work *w, size_t start, long *mink,
                              double *minc)
{
    size_t nc = w->nc, nrem = nc, i = start;
    for (size_t it = 0; it < nc; it++) {
        w->remaining[it] = it;
        w->spk[it] = LONG_MAX;
        w->spc[it] = INFINITY;
    }
    memset(w->sr, 0, w->nr);
    memset(w->sc, 0, nc);
    *mink = 0;
    *minc = 0.0;
    for (;;) {
        w->sr[i] = 1;
        size_t best = relax_row(w, i, nrem, *mink, *minc);
        size_t j = w->remaining[best];
        *mink = w->spk[j];
        *minc = w->spc[j];
        w->sc[j] = 1;
        /* Keep the scan order stable: shift rather than swap-remove, so that
         * ties resolve to the lowest column index on every run. */
        memmove(w->remaining + best, w->remaining + best + 1,
                (nrem - best - 1) * sizeof *w->remaining);
        nrem--;
        if (w->row4col[j] < 0)
            return j;
        i = (size_t)w->row4col[j];
    }
}

/* Updates the duals after a shortest path from cur and flips the path. */
static void augment(lap_work *w, size_t cur, size_t sink, long mink,
                    double minc)
{
    w->uk[cur] += mink;
    w->uc[cur] += minc;
    for (size_t i = 0; i < w->nr; i++) {
        if (w->sr[i] && i != cur) {
            size_t j = (size_t)w->col4row[i];
            w->uk[i] += mink - w->spk[j];
            w->uc[i] += minc - w->spc[j];
        }
    }
    for (size_t j = 0; j < w->nc; j++) {
        if (w->sc[j]) {
            w->vk[j] -= mink - w->spk[j];
            w->vc[j] -= minc - w->spc[j];
        }
    }
    long j = (long)sink;
    for (;;) {
        long i = w->path[j];
        w->row4col[j] = i;
        long prev = w->col4row[i];
        w->col4row[i] = j;
        j = prev;
        if ((size_t)i == cur)
            break;
    }
}

/* Solves with nr <= nc; col4row gets -1 for rows matched by a forbidden
 * edge. */
static int solve_wide(size_t nr, size_t nc, const double *cost, long *col4row)
{
    lap_work w;
    if (work_alloc(&w, nr, nc, cost) != MM_OK)
        return MM_ENOMEM;
    for (size_t cur = 0; cur < nr; cur++) {
        long mink;
        double minc;
        size_t sink = augmenting_path(&w, cur, &mink, &minc);
        augment(&w, cur, sink, mink, minc);
    }
    for (size_t i = 0; i < nr; i++) {
        long j = w.col4row[i];
        col4row[i] = (cost[i * nc + (size_t)j] == INFINITY) ? -1 : j;
    }
    work_free(&w);
    return MM_OK;
}

static int check_costs(size_t n, const double *cost, mm_err *err)
{
    for (size_t i = 0; i < n; i++) {
        if (isnan(cost[i]) || cost[i] == -INFINITY)
            return mm_err_set(err, MM_EINVAL,
                              "lap: cost entry %zu is %s", i,
                              isnan(cost[i]) ? "NaN" : "-inf");
    }
    return MM_OK;
}

/* Transposes cost (nr × nc, nr > nc), solves, and maps back. */
static int solve_tall(size_t nr, size_t nc, const double *cost, long *r2c)
{
    double *t = mm_alloc_array(mm_size_mul(nr, nc), sizeof *t);
    long *c2r = mm_alloc_array(nc, sizeof *c2r);
    int rc = MM_ENOMEM;
    if (!t || !c2r)
        goto fail;
    for (size_t i = 0; i < nr; i++)
        for (size_t j = 0; j < nc; j++)
            t[j * nr + i] = cost[i * nc + j];
    rc = solve_wide(nc, nr, t, c2r);
    if (rc != MM_OK)
        goto fail;
    for (size_t i = 0; i < nr; i++)
        r2c[i] = -1;
    for (size_t j = 0; j < nc; j++)
        if (c2r[j] >= 0)
            r2c[c2r[j]] = (long)j;
fail:
    free(t);
    free(c2r);
    return rc;
}

int mm_lap_solve(size_t nr, size_t nc, const double *cost, long *row_to_col,
                 double *total, mm_err *err)
{
    if ((nr && !row_to_col) || (nr && nc && !cost))
        return mm_err_set(err, MM_EINVAL, "lap: NULL argument");
    if (nc && nr > SIZE_MAX / sizeof(double) / nc)
        return mm_err_set(err, MM_EINVAL, "lap: %zu x %zu matrix is too large",
                          nr, nc);
    if (nr > (size_t)LONG_MAX || nc > (size_t)LONG_MAX)
        return mm_err_set(err, MM_EINVAL, "lap: dimension too large");
    int rc = check_costs(nr * nc, cost, err);
    if (rc != MM_OK)
        return rc;
    long *out = mm_alloc_array(nr, sizeof *out);
    if (!out)
        return mm_err_set(err, MM_ENOMEM, "lap: out of memory");
    if (nc == 0) {
        for (size_t i = 0; i < nr; i++)
            out[i] = -1;
    } else {
        rc = (nr <= nc) ? solve_wide(nr, nc, cost, out)
                        : solve_tall(nr, nc, cost, out);
    }
    if (rc != MM_OK) {
        free(out);
        return mm_err_set(err, rc, "lap: out of memory (%zu x %zu)", nr, nc);
    }
    double sum = 0.0;
    for (size_t i = 0; i < nr; i++) {
        row_to_col[i] = out[i];
        if (out[i] >= 0)
            sum += cost[i * nc + (size_t)out[i]];
    }
    if (total)
        *total = sum;
    free(out);
    return MM_OK;
}
