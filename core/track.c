#include "core/track.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/alpha.h"
#include "core/topology.h"
#include "core/voids.h"

void mm_track_opts_default(mm_track_opts *o)
{
    o->overlap = 0.5;
    o->reopen_gap = (size_t)-1;
    o->gap = 3;
    o->jaccard = 0.5;
}

uint64_t mm_track_atom_key(const char *chain, int resseq, char icode, const char *name)
{
    uint64_t h = 1469598103934665603ull;
    const unsigned char sep = 0x1f;
    const unsigned char *parts[2] = {(const unsigned char *)chain, (const unsigned char *)name};
    for (int p = 0; p < 2; p++) {
        for (const unsigned char *c = parts[p]; *c; c++)
            h = (h ^ *c) * 1099511628211ull;
        h = (h ^ sep) * 1099511628211ull;
        if (p == 0) {
            unsigned int v = (unsigned int)resseq;
            for (int k = 0; k < 4; k++, v >>= 8)
                h = (h ^ (v & 0xffu)) * 1099511628211ull;
            h = (h ^ (unsigned char)icode) * 1099511628211ull;
        }
    }
    return h;
}

static int by_u64(const void *pa, const void *pb)
{
    uint64_t a = *(const uint64_t *)pa, b = *(const uint64_t *)pb;
    return (a > b) - (a < b);
}

static void void_summary_free(mm_void_summary *v)
{
    free(v->lining);
    free(v->keys);
    free(v->tets);
}

void mm_frame_topo_free(mm_frame_topo *f)
{
    if (!f)
        return;
    for (size_t i = 0; i < f->n_voids; i++)
        void_summary_free(&f->voids[i]);
    free(f->voids);
    free(f->xyz);
    free(f->r);
    free(f->keys);
    free(f);
}

/* The squared radius of the sphere orthogonal to the four weighted points
 * of a cell (centres x, weights r²): the cell's value in the weighted alpha
 * filtration (core/persist.h; a cell is never attached).  Solved in long
 * double, as core/persist does for flat cells. */
static double cell_rho(const double *xyz, const double *r, const size_t *cell)
{
    const double *p0 = xyz + 3 * cell[0];
    long double g[3][4], d[3][3], lam[3];
    long double w0 = (long double)r[cell[0]] * r[cell[0]];
    for (int j = 0; j < 3; j++) {
        const double *pj = xyz + 3 * cell[j + 1];
        long double wj = (long double)r[cell[j + 1]] * r[cell[j + 1]], n2 = 0;
        for (int a = 0; a < 3; a++) {
            d[j][a] = (long double)pj[a] - p0[a];
            n2 += d[j][a] * d[j][a];
        }
        for (int a = 0; a < 3; a++)
            g[j][a] = d[j][a];
        g[j][3] = (n2 - wj + w0) / 2;
    }
    /* Gaussian elimination with partial pivoting: rows d_j · u = g_j3. */
    for (int i = 0; i < 3; i++) {
        int piv = i;
        for (int j = i + 1; j < 3; j++)
            if (fabsl(g[j][i]) > fabsl(g[piv][i]))
                piv = j;
        for (int a = 0; a < 4; a++) {
            long double t = g[i][a];
            g[i][a] = g[piv][a];
            g[piv][a] = t;
        }
        for (int j = i + 1; j < 3 && g[i][i] != 0; j++) {
            long double f = g[j][i] / g[i][i];
            for (int a = i; a < 4; a++)
                g[j][a] -= f * g[i][a];
        }
    }
    for (int i = 2; i >= 0; i--) {
        long double s2 = g[i][3];
        for (int j = i + 1; j < 3; j++)
            s2 -= g[i][j] * lam[j];
        lam[i] = g[i][i] != 0 ? s2 / g[i][i] : 0;
    }
    return (double)(lam[0] * lam[0] + lam[1] * lam[1] + lam[2] * lam[2] - w0);
}

/* Void k's persistence above the probe (Å): how much larger the probe may
 * grow before the void fills.  The void's class in the weighted alpha
 * filtration dies when its latest cell (largest value ρ) fills (elder
 * rule, as `molmorph cavities` pairs voids); ρ converted to a probe radius
 * as mm_persist_probe does: the mean over the cell's spheres of
 * sqrt(R² + ρ) − R.  This is cavities' fills_at_probe − probe, the death
 * half of the pair; the birth half (closes_at_probe) needs every simplex of
 * the triangulation, which costs the track 2.5 times its time. */
static double void_persistence(const mm_alpha_view *view, const mm_topology *t, size_t k)
{
    double best = -1;
    const size_t *cell = NULL;
    for (size_t i = t->void_start[k]; i < t->void_start[k + 1]; i++) {
        const size_t *c = view->cells + 4 * t->void_cells[i];
        double rho = cell_rho(view->xyz, view->r, c);
        if (!cell || rho > best) {
            best = rho;
            cell = c;
        }
    }
    if (!cell || best <= 0)
        return 0;
    double sum = 0;
    for (int q = 0; q < 4; q++) {
        double R = view->r[cell[q]];
        sum += sqrt(R * R + best) - R;
    }
    return sum / 4;
}

/* Copies void k's measures, lining, keys and tetrahedra into out. */
static int summarize_void(const mm_alpha_view *view, const mm_topology *t, const mm_void *v,
                          size_t k, const uint64_t *keys, mm_void_summary *out)
{
    size_t c0 = t->void_start[k], nc = t->void_start[k + 1] - c0;
    memset(out, 0, sizeof *out);
    out->volume = v->volume;
    out->area = v->area;
    out->clearance = v->clearance;
    out->ms_volume = v->ms_volume;
    out->ms_area = v->ms_area;
    out->persistence = void_persistence(view, t, k);
    memcpy(out->centre, v->centre, sizeof out->centre);
    out->n_lining = v->n_lining;
    out->lining = mm_alloc_array(v->n_lining, sizeof *out->lining);
    out->keys = mm_alloc_array(v->n_lining, sizeof *out->keys);
    out->tets = mm_alloc_array(nc, 12 * sizeof *out->tets);
    if (!out->lining || !out->keys || !out->tets)
        return -1;
    memcpy(out->lining, v->lining, v->n_lining * sizeof *out->lining);
    for (size_t i = 0; i < v->n_lining; i++)
        out->keys[i] = keys ? keys[v->lining[i]] : (uint64_t)v->lining[i];
    qsort(out->keys, v->n_lining, sizeof *out->keys, by_u64);
    for (size_t i = 0; i < v->n_lining; i++)
        if (out->n_keys == 0 || out->keys[i] != out->keys[out->n_keys - 1])
            out->keys[out->n_keys++] = out->keys[i];
    for (size_t j = 0; j < nc; j++) {
        const size_t *cell = view->cells + 4 * t->void_cells[c0 + j];
        for (int q = 0; q < 4; q++)
            memcpy(out->tets + 12 * j + 3 * q, view->xyz + 3 * cell[q], 3 * sizeof(double));
    }
    out->n_tets = nc;
    return 0;
}

static int copy_spheres(const mm_spheres *s, const uint64_t *keys, mm_frame_topo *f)
{
    size_t n = s->n;
    f->n_spheres = s->n;
    f->xyz = mm_alloc_array(n, 3 * sizeof *f->xyz);
    f->r = mm_alloc_array(n, sizeof *f->r);
    f->keys = mm_alloc_array(n, sizeof *f->keys);
    if (!f->xyz || !f->r || !f->keys)
        return -1;
    memcpy(f->xyz, s->xyz, 3 * s->n * sizeof *f->xyz);
    memcpy(f->r, s->r, s->n * sizeof *f->r);
    for (size_t i = 0; i < s->n; i++)
        f->keys[i] = keys ? keys[i] : (uint64_t)i;
    return 0;
}

int mm_track_analyze(const mm_spheres *s, const uint64_t *keys, mm_frame_topo **out,
                     mm_err *err)
{
    return mm_track_analyze_probe(s, keys, 0, out, err);
}

int mm_track_analyze_probe(const mm_spheres *s, const uint64_t *keys, double probe,
                           mm_frame_topo **out, mm_err *err)
{
    mm_alpha *a = NULL;
    mm_topology *t = NULL;
    mm_voids *v = NULL;
    mm_frame_topo *f = calloc(1, sizeof *f);
    int rc = f ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    if (!rc)
        rc = mm_alpha_create_flags(s->n, s->xyz, s->r, MM_ALPHA_LEAN, &a, err);
    if (!rc)
        rc = mm_topology_compute(a, &t, err);
    if (!rc)
        rc = mm_voids_compute_probe(a, t, probe, &v, err);
    if (rc)
        goto done;
    mm_alpha_view view;
    mm_alpha_get_view(a, &view);
    f->betti[0] = t->beta0;
    f->betti[1] = t->beta1;
    f->betti[2] = t->beta2;
    f->voids = mm_calloc_array(v->n, sizeof *f->voids);
    if (!f->voids || copy_spheres(s, keys, f)) {
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        goto done;
    }
    for (size_t k = 0; k < v->n; k++, f->n_voids++)
        if (summarize_void(&view, t, &v->voids[k], k, keys, &f->voids[k])) {
            f->n_voids++;
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
            goto done;
        }
    *out = f;
    f = NULL;
done:
    mm_frame_topo_free(f);
    mm_voids_free(v);
    mm_topology_free(t);
    mm_alpha_free(a);
    return rc;
}

static double orient(const double *a, const double *b, const double *c, const double *p)
{
    double u[3], v[3], w[3];
    for (int k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
        w[k] = p[k] - a[k];
    }
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
         + u[2] * (v[0] * w[1] - v[1] * w[0]);
}

/* p inside (or on) the tetrahedron t: on the same side of every face as
 * the opposite corner. */
static int in_tet(const double *t, const double *p)
{
    const double *q[4] = {t, t + 3, t + 6, t + 9};
    static const int face[4][4] = {{1, 2, 3, 0}, {0, 2, 3, 1}, {0, 1, 3, 2}, {0, 1, 2, 3}};
    for (int f = 0; f < 4; f++) {
        double s = orient(q[face[f][0]], q[face[f][1]], q[face[f][2]], q[face[f][3]]);
        double sp = orient(q[face[f][0]], q[face[f][1]], q[face[f][2]], p);
        if (s * sp < 0)
            return 0;
    }
    return 1;
}

long mm_frame_topo_locate(const mm_frame_topo *f, const double p[3])
{
    for (size_t i = 0; i < f->n_spheres; i++) {
        const double *c = f->xyz + 3 * i;
        double d2 = (p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1])
                  + (p[2] - c[2]) * (p[2] - c[2]);
        if (d2 < f->r[i] * f->r[i])
            return MM_WHERE_UNION;
    }
    for (size_t v = 0; v < f->n_voids; v++)
        for (size_t t = 0; t < f->voids[v].n_tets; t++)
            if (in_tet(f->voids[v].tets + 12 * t, p))
                return (long)v;
    return MM_WHERE_EXTERIOR;
}

const char *mm_track_event_name(int type)
{
    static const char *const names[] = {"appears", "vanishes",   "opens",  "closes",   "splits",
                                        "split_from", "merges", "absorbs", "reappears"};
    return type >= 0 && type <= MM_EVENT_REAPPEARS ? names[type] : "unknown";
}

/* A track while linking: its record plus a copy of the void it was last
 * seen as (its identity keys and centre), so that old frames can go. */
typedef struct tstate {
    mm_track t;
    size_t cap_events;
    uint64_t *keys;      /* the last void's keys, ascending */
    size_t n_keys, cap_keys;
    double centre[3];    /* the last void's centre */
    size_t last_frame;
    int open;            /* ended by opening to the exterior: may close again */
    int vanished;        /* ended by filling up: may reappear */
    int ended;
} tstate;

struct mm_track_linker {
    mm_track_opts o;
    tstate *v;
    size_t n, cap;
    int nomem;
    size_t nframes;      /* frames linked so far */
    mm_frame_topo *prev; /* the last frame linked (borrowed) */
};
typedef mm_track_linker linker;

static void add_event(linker *L, size_t id, size_t frame, int type, size_t other)
{
    mm_track *t = &L->v[id].t;
    if (t->n_events == L->v[id].cap_events) {
        size_t nc = L->v[id].cap_events ? 2 * L->v[id].cap_events : 4;
        mm_track_event *ne = mm_realloc_array(t->events, nc, sizeof *ne);
        if (!ne) {
            L->nomem = 1;
            return;
        }
        t->events = ne;
        L->v[id].cap_events = nc;
    }
    t->events[t->n_events++] = (mm_track_event){frame, type, other};
}

static void see(linker *L, size_t id, size_t frame, mm_void_summary *v)
{
    tstate *s = &L->v[id];
    v->track = id;
    if (v->n_keys > s->cap_keys) {
        uint64_t *nk = mm_realloc_array(s->keys, v->n_keys, sizeof *nk);
        if (!nk) {
            L->nomem = 1;
            return;
        }
        s->keys = nk;
        s->cap_keys = v->n_keys;
    }
    if (v->n_keys)
        memcpy(s->keys, v->keys, v->n_keys * sizeof *s->keys);
    s->n_keys = v->n_keys;
    memcpy(s->centre, v->centre, sizeof s->centre);
    s->last_frame = frame;
    s->t.last = frame;
    s->t.n_present++;
    s->open = s->vanished = s->ended = 0;
    if (v->volume > s->t.max_volume)
        s->t.max_volume = v->volume;
}

static size_t new_track(linker *L, size_t frame, mm_void_summary *v, int type, size_t other)
{
    if (L->n == L->cap) {
        size_t nc = L->cap ? 2 * L->cap : 16;
        tstate *nv = mm_realloc_array(L->v, nc, sizeof *nv);
        if (!nv) {
            L->nomem = 1;
            return 0;
        }
        L->v = nv;
        L->cap = nc;
    }
    size_t id = L->n++;
    memset(&L->v[id], 0, sizeof L->v[id]);
    L->v[id].t.id = id;
    L->v[id].t.first = frame;
    see(L, id, frame, v);
    add_event(L, id, frame, type, other);
    return id;
}

/* |A ∩ B| / min(|A|, |B|) of two ascending key sets. */
static double overlap_keys(const uint64_t *a, size_t na, const uint64_t *b, size_t nb)
{
    size_t i = 0, j = 0, common = 0;
    while (i < na && j < nb) {
        if (a[i] == b[j]) {
            common++;
            i++;
            j++;
        } else if (a[i] < b[j]) {
            i++;
        } else {
            j++;
        }
    }
    size_t m = na < nb ? na : nb;
    return m ? (double)common / (double)m : 0;
}

static double overlap(const mm_void_summary *a, const mm_void_summary *b)
{
    return overlap_keys(a->keys, a->n_keys, b->keys, b->n_keys);
}

typedef struct opair {
    double ov;
    size_t u, v;
} opair;

static int by_overlap(const void *pa, const void *pb)
{
    const opair *a = pa, *b = pb;
    if (a->ov != b->ov)
        return a->ov > b->ov ? -1 : 1;
    if (a->u != b->u)
        return a->u < b->u ? -1 : 1;
    return (a->v > b->v) - (a->v < b->v);
}

/* A void of the previous frame that nothing continued: ask what its own
 * space is now, at its last centre (its deepest point, core/voids.h): a
 * void there continues it (or absorbed it, when another track already
 * continues that void); inside a ball it vanished (filled); else it has
 * joined the exterior (opens: the cavity became a pocket). */
static void ended(linker *L, mm_frame_topo *cur, size_t f, size_t id, long *cont_cur)
{
    long where = mm_frame_topo_locate(cur, L->v[id].centre);
    if (where >= 0 && cont_cur[where] < 0) {
        cont_cur[where] = (long)id;
        see(L, id, f, &cur->voids[where]);
    } else if (where >= 0) {
        add_event(L, id, f, MM_EVENT_MERGES, (size_t)cont_cur[where]);
        add_event(L, (size_t)cont_cur[where], f, MM_EVENT_ABSORBS, id);
        L->v[id].ended = 1;
    } else {
        add_event(L, id, f, where == MM_WHERE_UNION ? MM_EVENT_VANISHES : MM_EVENT_OPENS,
                  (size_t)-1);
        L->v[id].ended = 1;
        L->v[id].open = where == MM_WHERE_EXTERIOR;
        L->v[id].vanished = where == MM_WHERE_UNION;
    }
}

/* |A ∩ B| / |A ∪ B| of two ascending key sets. */
static double jaccard_keys(const uint64_t *a, size_t na, const uint64_t *b, size_t nb)
{
    double ov = overlap_keys(a, na, b, nb), m = (double)(na < nb ? na : nb);
    double common = ov * m, uni = (double)na + (double)nb - common;
    return uni > 0 ? common / uni : 0;
}

/* How well ended track s accounts for void v of frame f (0: not at all).
 * A track that opened or vanished comes back (closes, reappears) when most
 * of the smaller lining is shared (overlap), within reopen_gap frames; any
 * ended track (also one that merged) comes back within `gap` frames when
 * the linings are nearly the same set (Jaccard >= jaccard): hysteresis, so
 * that a cavity flickering for a few frames stays one track. */
static double comeback(const linker *L, const tstate *s, const mm_void_summary *v, size_t f)
{
    if (!s->ended || s->last_frame >= f)
        return 0;
    size_t away = f - s->last_frame;
    double ov = overlap_keys(s->keys, s->n_keys, v->keys, v->n_keys);
    if ((s->open || s->vanished) && away <= L->o.reopen_gap && ov >= L->o.overlap)
        return ov;
    if (away <= L->o.gap + 1
        && jaccard_keys(s->keys, s->n_keys, v->keys, v->n_keys) >= L->o.jaccard)
        return ov;
    return 0;
}

/* A void of this frame that no track continues: an ended track coming back
 * (comeback), or a new track. */
static void unclaimed(linker *L, mm_void_summary *v, size_t f)
{
    size_t best = (size_t)-1;
    double best_ov = 0;
    for (size_t id = 0; id < L->n; id++) {
        double ov = comeback(L, &L->v[id], v, f);
        if (ov > best_ov) {
            best_ov = ov;
            best = id;
        }
    }
    if (best != (size_t)-1) {
        add_event(L, best, f, L->v[best].open ? MM_EVENT_CLOSES : MM_EVENT_REAPPEARS, (size_t)-1);
        see(L, best, f, v);
    } else {
        new_track(L, f, v, MM_EVENT_APPEARS, (size_t)-1);
    }
}

/* Pairs (u, v) of prev's and cur's voids whose overlap reaches the
 * threshold, best first; the previous voids' continuations are claimed in
 * that order. */
static void continue_pairs(linker *L, mm_frame_topo *prev, mm_frame_topo *cur, size_t f,
                           opair *pairs, size_t k, long *cont_prev, long *cont_cur)
{
    for (size_t i = 0; i < k; i++)
        if (cont_prev[pairs[i].u] < 0 && cont_cur[pairs[i].v] < 0) {
            size_t id = prev->voids[pairs[i].u].track;
            cont_prev[pairs[i].u] = (long)pairs[i].v;
            cont_cur[pairs[i].v] = (long)id;
            see(L, id, f, &cur->voids[pairs[i].v]);
        }
    for (size_t i = 0; i < k; i++) {
        size_t u = pairs[i].u, v = pairs[i].v, from = prev->voids[u].track;
        if (cont_cur[v] < 0 && cont_prev[u] >= 0) {
            size_t id = new_track(L, f, &cur->voids[v], MM_EVENT_SPLIT_FROM, from);
            add_event(L, from, f, MM_EVENT_SPLITS, id);
            cont_cur[v] = (long)id;
        } else if (cont_prev[u] < 0 && cont_cur[v] >= 0) {
            add_event(L, from, f, MM_EVENT_MERGES, (size_t)cont_cur[v]);
            add_event(L, (size_t)cont_cur[v], f, MM_EVENT_ABSORBS, from);
            L->v[from].ended = 1;
            cont_prev[u] = (long)v;
        }
    }
}

static int link_frame(linker *L, mm_frame_topo *prev, mm_frame_topo *cur, size_t f)
{
    size_t np = prev->n_voids, nc = cur->n_voids, k = 0;
    opair *pairs = mm_alloc_array(mm_size_mul(np, nc), sizeof *pairs);
    long *cont_prev = mm_alloc_array(np, sizeof *cont_prev);
    long *cont_cur = mm_alloc_array(nc, sizeof *cont_cur);
    int rc = pairs && cont_prev && cont_cur ? 0 : -1;
    for (size_t u = 0; !rc && u < np; u++)
        for (size_t v = 0; v < nc; v++) {
            double ov = overlap(&prev->voids[u], &cur->voids[v]);
            if (ov >= L->o.overlap)
                pairs[k++] = (opair){ov, u, v};
        }
    if (rc)
        goto done;
    qsort(pairs, k, sizeof *pairs, by_overlap);
    for (size_t u = 0; u < np; u++)
        cont_prev[u] = -1;
    for (size_t v = 0; v < nc; v++)
        cont_cur[v] = -1;
    continue_pairs(L, prev, cur, f, pairs, k, cont_prev, cont_cur);
    for (size_t u = 0; u < np; u++)
        if (cont_prev[u] < 0)
            ended(L, cur, f, prev->voids[u].track, cont_cur);
    for (size_t v = 0; v < nc; v++)
        if (cont_cur[v] < 0)
            unclaimed(L, &cur->voids[v], f);
done:
    free(pairs);
    free(cont_prev);
    free(cont_cur);
    return rc;
}

int mm_track_linker_create(const mm_track_opts *o, mm_track_linker **out, mm_err *err)
{
    linker *L = calloc(1, sizeof *L);
    if (!L)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    if (o)
        L->o = *o;
    else
        mm_track_opts_default(&L->o);
    *out = L;
    return MM_OK;
}

int mm_track_linker_add(mm_track_linker *L, mm_frame_topo *f, mm_err *err)
{
    size_t k = L->nframes;
    int rc = 0;
    if (L->nomem)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    if (k == 0)
        for (size_t v = 0; v < f->n_voids; v++)
            new_track(L, 0, &f->voids[v], MM_EVENT_APPEARS, (size_t)-1);
    else
        rc = link_frame(L, L->prev, f, k);
    if (rc || L->nomem) {
        L->nomem = 1;
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    L->prev = f;
    L->nframes++;
    return MM_OK;
}

size_t mm_track_linker_count(const mm_track_linker *L)
{
    return L->n;
}

const mm_track *mm_track_linker_track(const mm_track_linker *L, size_t id)
{
    return id < L->n ? &L->v[id].t : NULL;
}

int mm_track_linker_finish(mm_track_linker *L, mm_tracks **out, mm_err *err)
{
    mm_tracks *t = calloc(1, sizeof *t);
    if (L->nomem || !t || (L->n && !(t->tracks = mm_alloc_array(L->n, sizeof *t->tracks)))) {
        free(t);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    for (size_t i = 0; i < L->n; i++) {
        t->tracks[i] = L->v[i].t;
        L->v[i].t.events = NULL;
        L->v[i].t.n_events = 0;
    }
    t->n = L->n;
    L->prev = NULL;
    *out = t;
    return MM_OK;
}

void mm_track_linker_free(mm_track_linker *L)
{
    if (!L)
        return;
    for (size_t i = 0; i < L->n; i++) {
        free(L->v[i].t.events);
        free(L->v[i].keys);
    }
    free(L->v);
    free(L);
}

int mm_track_link(mm_frame_topo **frames, size_t nframes, const mm_track_opts *o,
                  mm_tracks **out, mm_err *err)
{
    mm_track_linker *L = NULL;
    int rc = mm_track_linker_create(o, &L, err);
    for (size_t f = 0; f < nframes && !rc; f++)
        rc = mm_track_linker_add(L, frames[f], err);
    if (!rc)
        rc = mm_track_linker_finish(L, out, err);
    mm_track_linker_free(L);
    return rc;
}

void mm_tracks_free(mm_tracks *t)
{
    if (!t)
        return;
    for (size_t i = 0; i < t->n; i++)
        free(t->tracks[i].events);
    free(t->tracks);
    free(t);
}
