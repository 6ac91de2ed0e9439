#include "formats/source_track.h"

#include "core/alloc.h"

#include <stdlib.h>
#include <string.h>

/* The frames of one chunk while it is analysed. */
typedef struct chunk {
    size_t n, loaded;
    mm_frame *fr;
    mm_selection **sel;
    mm_spheres **sph;
    uint64_t **keys;
    const char **labels;
} chunk;

static void chunk_free(chunk *c)
{
    for (size_t i = 0; i < c->loaded; i++) {
        mm_frame_release(&c->fr[i]);
        mm_selection_free(c->sel[i]);
        mm_spheres_free(c->sph[i]);
        free(c->keys[i]);
    }
    free(c->fr);
    free(c->sel);
    free(c->sph);
    free(c->keys);
    free(c->labels);
}

/* Loads, selects and turns into spheres frame k0 + i for i < n, stopping at
 * the first frame that fails (c->loaded frames are then complete). */
static int chunk_load(mm_source *src, size_t k0, const mm_policy *policy, chunk *c, mm_err *err)
{
    size_t n = c->n;
    c->fr = mm_calloc_array(n, sizeof *c->fr);
    c->sel = mm_calloc_array(n, sizeof *c->sel);
    c->sph = mm_calloc_array(n, sizeof *c->sph);
    c->keys = mm_calloc_array(n, sizeof *c->keys);
    c->labels = mm_calloc_array(n, sizeof *c->labels);
    if (!c->fr || !c->sel || !c->sph || !c->keys || !c->labels)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < n; i++) {
        mm_policy p = *policy;
        int rc = mm_source_frame(src, k0 + i, &c->fr[i], err);
        if (rc)
            return rc;
        c->loaded = i + 1;
        c->labels[i] = c->fr[i].label;
        p.model = c->fr[i].model;
        p.input_select = c->fr[i].select;
        rc = mm_select(c->fr[i].mol, &p, &c->sel[i], err);
        if (!rc)
            rc = mm_select_spheres(c->fr[i].mol, c->sel[i], p.probe, &c->sph[i], NULL, 0, err);
        if (!rc)
            rc = mm_tracking_keys(c->fr[i].mol, c->sel[i], &c->keys[i], err);
        if (rc) {
            c->loaded = i;
            mm_frame_release(&c->fr[i]);
            mm_selection_free(c->sel[i]);
            mm_spheres_free(c->sph[i]);
            return rc;
        }
    }
    return MM_OK;
}

/* Frames [k0, k0 + n) of src into out: frames are read one after the other
 * and analysed in parallel.  A frame that fails to load stops the loading;
 * the frames before it are still analysed, so that an earlier frame's
 * analysis error wins over the later loading error. */
static int run_chunk(mm_source *src, size_t k0, size_t n, const mm_policy *policy,
                     mm_tracking_frame *out, mm_err *err)
{
    chunk c;
    mm_err load_err;
    memset(&c, 0, sizeof c);
    c.n = n;
    int load = chunk_load(src, k0, policy, &c, &load_err);
    int rc = c.keys ? mm_tracking_analyze(c.sph, (const uint64_t *const *)c.keys, c.labels,
                                          c.loaded, out, err)
                    : MM_OK;
    if (!rc && load)
        rc = mm_err_set(err, load_err.code, "%s", load_err.msg);
    for (size_t i = 0; i < c.loaded && !rc; i++) {
        rc = mm_tracking_frame_keep(&out[i], c.fr[i].mol, c.sel[i], c.fr[i].label, err);
        out[i].time_ps = c.fr[i].time_ps;
        out[i].has_time = c.fr[i].has_time;
    }
    chunk_free(&c);
    return rc;
}

int mm_source_track(mm_source *src, const char *source, const mm_policy *policy,
                    const mm_track_opts *to, mm_source_progress_fn progress, void *ctx,
                    mm_tracking_result **out, mm_err *err)
{
    size_t nf = mm_source_nframes(src), chunk_frames = 32;
    mm_tracking_frame *frames = mm_calloc_array(nf, sizeof *frames);
    int rc = frames ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; k < nf && !rc; k += chunk_frames) {
        size_t end = k + chunk_frames < nf ? k + chunk_frames : nf;
        rc = run_chunk(src, k, end - k, policy, frames + k, err);
        if (!rc && progress)
            progress(end, nf, ctx);
    }
    if (!rc)
        return mm_tracking_link(frames, nf, source, policy->probe, to, out, err);
    for (size_t k = 0; frames && k < nf; k++)
        mm_tracking_frame_free(&frames[k]);
    free(frames);
    return rc;
}
