#include "core/tracking.h"

#include "core/alloc.h"

#ifdef _OPENMP
#include <omp.h>
#endif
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

int mm_tracking_frame_keep(mm_tracking_frame *f, const mm_mol *m, const mm_selection *sel,
                           const char *label, mm_err *err)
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
            f->lining[v][i] = m->atoms[sel->atom[s->lining[i]]];
    }
    return MM_OK;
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
    /* The lowest failing frame's error, whatever order the threads finish
     * in, so that the message does not depend on the thread count. */
    size_t lowest = n;
    mm_err first;
    int threads = thread_count();
    (void)threads;
#pragma omp parallel for schedule(dynamic) num_threads(threads)
    for (long i = 0; i < (long)n; i++) {
        mm_err e;
        if (mm_track_analyze(sph[i], keys ? keys[i] : NULL, &out[i].topo, &e) == MM_OK)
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
    mm_tracks_free(r->tracks);
    free(r->source);
    free(r);
}

int mm_tracking_link(mm_tracking_frame *frames, size_t nf, const char *source, double probe,
                     const mm_track_opts *to, mm_tracking_result **out, mm_err *err)
{
    mm_tracking_result *r = calloc(1, sizeof *r);
    mm_frame_topo **topo = mm_alloc_array(nf, sizeof *topo);
    int rc = r && topo ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    if (r) {
        r->frames = frames;
        r->nframes = nf;
        r->probe = probe;
        r->overlap = to->overlap;
        r->source = strdup(source ? source : "");
        if (!rc && !r->source)
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    } else {
        for (size_t k = 0; frames && k < nf; k++)
            mm_tracking_frame_free(&frames[k]);
        free(frames);
    }
    for (size_t k = 0; k < nf && !rc; k++)
        topo[k] = frames[k].topo;
    if (!rc)
        rc = mm_track_link(topo, nf, to, &r->tracks, err);
    free(topo);
    if (rc) {
        mm_tracking_result_free(r);
        return rc;
    }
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
        rc = mm_tracking_analyze(sph, same, NULL, nf, frames, err);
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
