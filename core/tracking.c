#include "core/tracking.h"

#include "core/alloc.h"

#ifdef _OPENMP
#include <omp.h>
#endif
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int mm_tracking_keys(const mm_mol *m, const mm_selection *sel, uint64_t **out, mm_err *err)
{
    uint64_t *k = mm_alloc_array(sel->n, sizeof *k);
    if (!k)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < sel->n; i++) {
        const mm_atom *a = &m->atoms[sel->atom[i]];
        k[i] = mm_track_atom_key(a->chain, a->resseq, a->icode, a->name);
    }
    *out = k;
    return MM_OK;
}

/* Labels f and copies the lining atoms of every void, lining sphere i
 * being at(ctx, i). */
static int keep_lining(mm_tracking_frame *f, const mm_atom *(*at)(const void *, size_t),
                       const void *ctx, const char *label, mm_err *err)
{
    snprintf(f->label, sizeof f->label, "%s", label);
    f->lining = mm_calloc_array(f->topo->n_voids, sizeof *f->lining);
    if (!f->lining)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t v = 0; v < f->topo->n_voids; v++) {
        const mm_void_summary *s = &f->topo->voids[v];
        if (!(f->lining[v] = mm_alloc_array(s->n_lining, sizeof **f->lining)))
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        for (size_t i = 0; i < s->n_lining; i++)
            f->lining[v][i] = *at(ctx, s->lining[i]);
    }
    return MM_OK;
}

typedef struct molsel {
    const mm_mol *m;
    const mm_selection *sel;
} molsel;

static const mm_atom *molsel_at(const void *ctx, size_t i)
{
    const molsel *ms = ctx;
    return &ms->m->atoms[ms->sel->atom[i]];
}

static const mm_atom *array_at(const void *ctx, size_t i)
{
    return (const mm_atom *)ctx + i;
}

int mm_tracking_frame_keep(mm_tracking_frame *f, const mm_mol *m, const mm_selection *sel,
                           const char *label, mm_err *err)
{
    molsel ms = {m, sel};
    return keep_lining(f, molsel_at, &ms, label, err);
}

int mm_tracking_frame_keep_atoms(mm_tracking_frame *f, const mm_atom *atoms, const char *label,
                                 mm_err *err)
{
    return keep_lining(f, array_at, atoms, label, err);
}

void mm_tracking_frame_free(mm_tracking_frame *f)
{
    if (!f)
        return;
    for (size_t v = 0; f->lining && f->topo && v < f->topo->n_voids; v++)
        free(f->lining[v]);
    free(f->lining);
    mm_frame_topo_free(f->topo);
    memset(f, 0, sizeof *f);
}

int mm_tracking_frame_analyze(const mm_spheres *sph, const mm_mol *m, const mm_selection *sel,
                              const char *label, mm_tracking_frame *out, mm_err *err)
{
    uint64_t *keys = NULL;
    memset(out, 0, sizeof *out);
    int rc = mm_tracking_keys(m, sel, &keys, err);
    if (!rc)
        rc = mm_track_analyze(sph, keys, &out->topo, err);
    if (!rc)
        rc = mm_tracking_frame_keep(out, m, sel, label, err);
    free(keys);
    return rc;
}

static int thread_count(void)
{
#ifdef _OPENMP
    /* All cores unless the user says otherwise: OpenMP's default team can be
     * smaller than the machine. */
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    return getenv("OMP_NUM_THREADS") || cores < 1 ? omp_get_max_threads() : (int)cores;
#else
    return 1;
#endif
}

int mm_tracking_analyze(mm_spheres *const *sph, const uint64_t *const *keys,
                        const char *const *labels, size_t n, mm_tracking_frame *out,
                        mm_err *err)
{
    return mm_tracking_analyze_probe(sph, keys, labels, n, 0, out, err);
}

int mm_tracking_analyze_probe(mm_spheres *const *sph, const uint64_t *const *keys,
                              const char *const *labels, size_t n, double probe,
                              mm_tracking_frame *out, mm_err *err)
{
    /* The lowest failing frame's error, whatever order the threads finish
     * in, so that the message does not depend on the thread count. */
    size_t lowest = n;
    mm_err first;
    int threads = thread_count();
    (void)threads;
#pragma omp parallel for schedule(dynamic) num_threads(threads)
    for (long i = 0; i < (long)n; i++) {
        mm_err e;
        if (mm_track_analyze_probe(sph[i], keys ? keys[i] : NULL, probe, &out[i].topo, &e)
            == MM_OK)
            continue;
#pragma omp critical
        if ((size_t)i < lowest) {
            lowest = (size_t)i;
            first = e;
        }
    }
    if (lowest == n)
        return MM_OK;
    if (labels)
        return mm_err_set(err, first.code, "%s: %s", labels[lowest], first.msg);
    return mm_err_set(err, first.code, "frame %zu: %s", lowest + 1, first.msg);
}

void mm_tracking_result_free(mm_tracking_result *r)
{
    if (!r)
        return;
    for (size_t k = 0; r->frames && k < r->nframes; k++)
        mm_tracking_frame_free(&r->frames[k]);
    free(r->frames);
    for (size_t i = 0; r->info && r->tracks && i < r->tracks->n; i++)
        free(r->info[i].residues);
    free(r->info);
    mm_tracks_free(r->tracks);
    free(r->source);
    free(r);
}

struct mm_tracking_stream {
    mm_track_linker *L;
    mm_tracking_result *r;  /* tracks NULL until the finish */
    size_t n_info, cap_info;
    mm_tracking_sink sink;
    void *ctx;
};

int mm_tracking_stream_create(const char *source, double probe, const mm_track_opts *to,
                              mm_tracking_sink sink, void *ctx, mm_tracking_stream **out,
                              mm_err *err)
{
    mm_tracking_stream *s = calloc(1, sizeof *s);
    if (!s || !(s->r = calloc(1, sizeof *s->r))
        || !(s->r->source = strdup(source ? source : ""))) {
        mm_tracking_stream_free(s);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    int rc = mm_track_linker_create(to, &s->L, err);
    if (rc) {
        mm_tracking_stream_free(s);
        return rc;
    }
    s->r->probe = probe;
    mm_track_opts def;
    mm_track_opts_default(&def);
    s->r->overlap = to ? to->overlap : def.overlap;
    s->r->gap = to ? to->gap : def.gap;
    s->r->jaccard = to ? to->jaccard : def.jaccard;
    s->sink = sink;
    s->ctx = ctx;
    *out = s;
    return MM_OK;
}

static int by_residue(const mm_atom *a, const mm_atom *b)
{
    int c = strcmp(a->chain, b->chain);
    if (!c)
        c = (a->resseq > b->resseq) - (a->resseq < b->resseq);
    if (!c)
        c = (a->icode > b->icode) - (a->icode < b->icode);
    return c;
}

/* Adds a's residue to the ordered set of info unless it is there. */
static int add_residue(mm_tracking_track_info *info, const mm_atom *a)
{
    size_t lo = 0, hi = info->n_residues;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        int c = by_residue(&info->residues[mid], a);
        if (c == 0)
            return 0;
        if (c < 0)
            lo = mid + 1;
        else
            hi = mid;
    }
    if (info->n_residues == info->cap_residues) {
        size_t nc = info->cap_residues ? 2 * info->cap_residues : 8;
        mm_atom *na = mm_realloc_array(info->residues, nc, sizeof *na);
        if (!na)
            return -1;
        info->residues = na;
        info->cap_residues = nc;
    }
    memmove(info->residues + lo + 1, info->residues + lo,
            (info->n_residues - lo) * sizeof *info->residues);
    info->residues[lo] = *a;
    info->n_residues++;
    return 0;
}

/* Grows the info array to the linker's track count (new entries zeroed). */
static int grow_info(mm_tracking_stream *s)
{
    size_t n = mm_track_linker_count(s->L);
    if (n > s->cap_info) {
        size_t nc = s->cap_info ? 2 * s->cap_info : 16;
        while (nc < n)
            nc *= 2;
        mm_tracking_track_info *ni = mm_realloc_array(s->r->info, nc, sizeof *ni);
        if (!ni)
            return -1;
        s->r->info = ni;
        s->cap_info = nc;
    }
    if (n > s->n_info)
        memset(s->r->info + s->n_info, 0, (n - s->n_info) * sizeof *s->r->info);
    s->n_info = n;
    return 0;
}

/* Betti ranges, times and each track's info from frame f (index k). */
static int gather(mm_tracking_stream *s, const mm_tracking_frame *f, size_t k)
{
    mm_tracking_result *r = s->r;
    for (int b = 0; b < 3; b++) {
        long x = f->topo->betti[b];
        r->betti_min[b] = k == 0 || x < r->betti_min[b] ? x : r->betti_min[b];
        r->betti_max[b] = k == 0 || x > r->betti_max[b] ? x : r->betti_max[b];
    }
    r->timed |= f->has_time;
    if (grow_info(s))
        return -1;
    for (size_t v = 0; v < f->topo->n_voids; v++) {
        const mm_void_summary *vs = &f->topo->voids[v];
        mm_tracking_track_info *in = &r->info[vs->track];
        if (!in->seen) {
            memcpy(in->first_centre, vs->centre, sizeof in->first_centre);
            in->min_volume = vs->volume;
            in->ms_min_volume = in->ms_max_volume = vs->ms_volume;
            in->seen = 1;
        }
        in->volume_sum += vs->volume;
        in->persistence_sum += vs->persistence;
        in->ms_min_volume = fmin(in->ms_min_volume, vs->ms_volume);
        in->ms_max_volume = fmax(in->ms_max_volume, vs->ms_volume);
        in->min_volume = vs->volume < in->min_volume ? vs->volume : in->min_volume;
        for (size_t i = 0; i < vs->n_lining; i++)
            if (add_residue(in, &f->lining[v][i]))
                return -1;
    }
    return 0;
}

int mm_tracking_stream_add(mm_tracking_stream *s, mm_tracking_frame *f, mm_err *err)
{
    size_t k = s->r->nframes;
    int rc = mm_track_linker_add(s->L, f->topo, err);
    if (!rc && gather(s, f, k))
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    if (rc)
        return rc;
    s->r->nframes++;
    return s->sink ? s->sink(s->ctx, s->r, f, k, err) : MM_OK;
}

static size_t uf_find(size_t *parent, size_t i)
{
    while (parent[i] != i)
        i = parent[i] = parent[parent[i]];
    return i;
}

typedef struct sig_id {
    double sig;
    size_t id;
} sig_id;

static int by_significance(const void *pa, const void *pb)
{
    const sig_id *a = pa, *b = pb;
    if (a->sig != b->sig)
        return a->sig > b->sig ? -1 : 1;
    return (a->id > b->id) - (a->id < b->id);
}

/* |A ∩ B| / |A ∪ B| of the residues that lined tracks i and j (both
 * ordered by by_residue). */
static double residue_jaccard(const mm_tracking_track_info *a, const mm_tracking_track_info *b)
{
    size_t i = 0, j = 0, both = 0;
    while (i < a->n_residues && j < b->n_residues) {
        int c = by_residue(&a->residues[i], &b->residues[j]);
        both += c == 0;
        i += c <= 0;
        j += c >= 0;
    }
    size_t any = a->n_residues + b->n_residues - both;
    return any ? (double)both / (double)any : 0;
}

/* Whether a split or merge between tracks i and j joins their families:
 * only when both last MM_TRACKING_KIN_FRAMES frames or more and the
 * residues that lined them overlap by MM_TRACKING_KIN_JACCARD or more (the
 * shared lining is a real fraction of both).  Without the rule every crumb
 * that splits off a big void for a frame and merges back chains cavities
 * into one family: 119 of adk_dims.dcd's 393 tracks at probe 1.4 (15 with
 * it). */
static int kin(const mm_tracking_result *r, size_t i, size_t j)
{
    const mm_track *a = &r->tracks->tracks[i], *b = &r->tracks->tracks[j];
    return a->n_present >= MM_TRACKING_KIN_FRAMES && b->n_present >= MM_TRACKING_KIN_FRAMES
        && residue_jaccard(&r->info[i], &r->info[j]) >= MM_TRACKING_KIN_JACCARD;
}

/* Significance and rank of every track, and the families that splits and
 * merges join (union-find, see kin), numbered in rank order. */
static int rank_tracks(mm_tracking_result *r)
{
    size_t n = r->tracks->n;
    sig_id *order = mm_alloc_array(n ? n : 1, sizeof *order);
    size_t *parent = mm_alloc_array(n ? n : 1, sizeof *parent);
    size_t *fam = mm_alloc_array(n ? n : 1, sizeof *fam);
    if (!order || !parent || !fam) {
        free(order);
        free(parent);
        free(fam);
        return -1;
    }
    for (size_t i = 0; i < n; i++)
        parent[i] = i;
    for (size_t i = 0; i < n; i++) {
        const mm_track *t = &r->tracks->tracks[i];
        double presence = r->nframes ? (double)t->n_present / (double)r->nframes : 0;
        double mean = t->n_present ? r->info[i].volume_sum / (double)t->n_present : 0;
        double persistence = t->n_present ? r->info[i].persistence_sum / (double)t->n_present : 0;
        r->info[i].significance = presence * mean * persistence;
        order[i] = (sig_id){r->info[i].significance, i};
        fam[i] = (size_t)-1;
        for (size_t e = 0; e < t->n_events; e++)
            if (t->events[e].other != (size_t)-1 && t->events[e].other < n
                && kin(r, i, t->events[e].other))
                parent[uf_find(parent, i)] = uf_find(parent, t->events[e].other);
    }
    qsort(order, n, sizeof *order, by_significance);
    r->n_families = 0;
    for (size_t k = 0; k < n; k++) {
        size_t i = order[k].id, root = uf_find(parent, i);
        r->info[i].rank = k + 1;
        if (fam[root] == (size_t)-1)
            fam[root] = r->n_families++;
        r->info[i].family = fam[root];
    }
    free(order);
    free(parent);
    free(fam);
    return 0;
}

int mm_tracking_stream_finish(mm_tracking_stream *s, mm_tracking_result **out, mm_err *err)
{
    int rc = grow_info(s) ? mm_err_set(err, MM_ENOMEM, "out of memory") : MM_OK;
    if (!rc)
        rc = mm_track_linker_finish(s->L, &s->r->tracks, err);
    if (!rc && rank_tracks(s->r))
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    if (rc)
        return rc;
    *out = s->r;
    s->r = NULL;
    return MM_OK;
}

void mm_tracking_stream_free(mm_tracking_stream *s)
{
    if (!s)
        return;
    if (s->r) {
        for (size_t i = 0; s->r->info && i < s->n_info; i++)
            free(s->r->info[i].residues);
        free(s->r->info);
        s->r->info = NULL;
        mm_tracking_result_free(s->r);
    }
    mm_track_linker_free(s->L);
    free(s);
}

int mm_tracking_link(mm_tracking_frame *frames, size_t nf, const char *source, double probe,
                     const mm_track_opts *to, mm_tracking_result **out, mm_err *err)
{
    mm_tracking_stream *s = NULL;
    mm_tracking_result *r = NULL;
    int rc = mm_tracking_stream_create(source, probe, to, NULL, NULL, &s, err);
    for (size_t k = 0; k < nf && !rc; k++)
        rc = mm_tracking_stream_add(s, &frames[k], err);
    if (!rc)
        rc = mm_tracking_stream_finish(s, &r, err);
    mm_tracking_stream_free(s);
    if (rc) {
        for (size_t k = 0; frames && k < nf; k++)
            mm_tracking_frame_free(&frames[k]);
        free(frames);
        return rc;
    }
    r->frames = frames;
    *out = r;
    return MM_OK;
}

int mm_tracking_spheres(mm_spheres *const *sph, size_t nf, const uint64_t *keys,
                        const mm_mol *m, const mm_selection *sel, const char *source,
                        double probe, const mm_track_opts *to, mm_tracking_result **out,
                        mm_err *err)
{
    mm_tracking_frame *frames = mm_calloc_array(nf, sizeof *frames);
    const uint64_t **same = mm_calloc_array(nf, sizeof *same);
    int rc = frames && same ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; !rc && k < nf; k++)
        same[k] = keys;
    if (!rc)
        rc = mm_tracking_analyze_probe(sph, same, NULL, nf, probe, frames, err);
    for (size_t k = 0; k < nf && !rc; k++) {
        char label[64];
        snprintf(label, sizeof label, "frame %zu", k + 1);
        rc = mm_tracking_frame_keep(&frames[k], m, sel, label, err);
    }
    free(same);
    if (!rc)
        return mm_tracking_link(frames, nf, source, probe, to, out, err);
    for (size_t k = 0; frames && k < nf; k++)
        mm_tracking_frame_free(&frames[k]);
    free(frames);
    return rc;
}

/* Particle identity: its atom's key, or for a hierarchy sphere its index. */
static uint64_t particle_key(const mm_atom *a, size_t i)
{
    if (a->name[0] == 'S' && !strcmp(a->resname, "SPH"))
        return (uint64_t)i;
    return mm_track_atom_key(a->chain, a->resseq, a->icode, a->name);
}

int mm_tracking_particle_keys(const mm_particles *p, uint64_t **out, mm_err *err)
{
    uint64_t *k = mm_alloc_array(p->n ? p->n : 1, sizeof *k);
    if (!k)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < p->n; i++)
        k[i] = particle_key(&p->atoms[i], i);
    *out = k;
    return MM_OK;
}

int mm_tracking_particles_frame(const mm_particles *p, const uint64_t *keys, const double *xyz,
                                const double *r, double grow, double probe, const char *label,
                                mm_tracking_frame *out, mm_err *err)
{
    mm_spheres *sph = NULL;
    memset(out, 0, sizeof *out);
    int rc = mm_spheres_create(p->n, &sph, err);
    if (!rc) {
        memcpy(sph->xyz, xyz, 3 * p->n * sizeof(double));
        for (size_t i = 0; i < p->n; i++)
            sph->r[i] = (r ? r[i] : p->ra[i]) + grow;
        rc = mm_track_analyze_probe(sph, keys, probe, &out->topo, err);
    }
    if (!rc)
        rc = mm_tracking_frame_keep_atoms(out, p->atoms, label, err);
    mm_spheres_free(sph);
    if (rc)
        mm_tracking_frame_free(out);
    return rc;
}

int mm_tracking_particles(const mm_particles *p, const mm_morph_result *r, double probe,
                          const mm_track_opts *to, mm_tracking_result **out, mm_err *err)
{
    size_t nf = r->frames, n = p->n;
    mm_spheres **sph = mm_calloc_array(nf, sizeof *sph);
    uint64_t *keys = mm_alloc_array(n, sizeof *keys);
    mm_mol *mol = NULL;
    mm_selection sel = {n, mm_alloc_array(n, sizeof(size_t)), n, 0, 0, 0, 0, 0};
    int rc = sph && keys && sel.atom ? mm_mol_create("morph", "pdb", &mol, err)
                                     : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; !rc && i < n; i++) {
        rc = mm_mol_add_atom(mol, &p->atoms[i], err);
        sel.atom[i] = i;
        keys[i] = particle_key(&p->atoms[i], i);
    }
    for (size_t f = 0; !rc && f < nf; f++) {
        if ((rc = mm_spheres_create(n, &sph[f], err)))
            break;
        memcpy(sph[f]->xyz, r->xyz + 3 * n * f, 3 * n * sizeof(double));
        for (size_t i = 0; i < n; i++)
            sph[f]->r[i] = r->r ? r->r[f * n + i] : p->ra[i];
    }
    if (!rc)
        rc = mm_tracking_spheres(sph, nf, keys, mol, &sel, "morph", probe, to, out, err);
    for (size_t f = 0; sph && f < nf; f++)
        mm_spheres_free(sph[f]);
    free(sph);
    free(keys);
    free(sel.atom);
    mm_mol_free(mol);
    return rc;
}
