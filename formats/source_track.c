#include "formats/source_track.h"

#include "core/alloc.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The frames of one chunk while it is analysed: of each frame only its
 * spheres, keys and selected atoms, so that the window holds no frame's
 * whole molecule (a solvated trajectory selects a few % of its atoms). */
typedef struct chunk {
    size_t n, loaded;
    mm_spheres **sph;
    uint64_t **keys;
    mm_atom **atoms;
    char (*labels)[256];
    const char **label_ptr;
    double *time_ps;
    int *has_time;
} chunk;

static void chunk_free(chunk *c)
{
    for (size_t i = 0; i < c->loaded; i++) {
        mm_spheres_free(c->sph[i]);
        free(c->keys[i]);
        free(c->atoms[i]);
    }
    free(c->sph);
    free(c->keys);
    free(c->atoms);
    free(c->labels);
    free(c->label_ptr);
    free(c->time_ps);
    free(c->has_time);
}

/* Spheres, keys and a copy of the selected atoms of frame fr into slot i. */
static int chunk_take(chunk *c, size_t i, const mm_frame *fr, const mm_policy *policy,
                      mm_err *err)
{
    mm_policy p = *policy;
    mm_selection *sel = NULL;
    p.model = fr->model;
    p.input_select = fr->select;
    int rc = mm_select(fr->mol, &p, &sel, err);
    if (!rc)
        rc = mm_select_spheres(fr->mol, sel, p.probe, &c->sph[i], NULL, 0, err);
    if (!rc)
        rc = mm_tracking_keys(fr->mol, sel, &c->keys[i], err);
    if (!rc && !(c->atoms[i] = mm_alloc_array(sel->n ? sel->n : 1, sizeof **c->atoms)))
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t j = 0; !rc && j < sel->n; j++)
        c->atoms[i][j] = fr->mol->atoms[sel->atom[j]];
    if (rc) {
        mm_spheres_free(c->sph[i]);
        free(c->keys[i]);
        free(c->atoms[i]);
    }
    mm_selection_free(sel);
    snprintf(c->labels[i], sizeof c->labels[i], "%s", fr->label);
    c->label_ptr[i] = c->labels[i];
    c->time_ps[i] = fr->time_ps;
    c->has_time[i] = fr->has_time;
    return rc;
}

/* Loads, selects and turns into spheres frame k0 + i for i < n, stopping at
 * the first frame that fails (c->loaded frames are then complete).  Each
 * frame is released as soon as what the analysis needs is copied. */
static int chunk_load(mm_source *src, size_t k0, const mm_policy *policy, chunk *c, mm_err *err)
{
    size_t n = c->n;
    c->sph = mm_calloc_array(n, sizeof *c->sph);
    c->keys = mm_calloc_array(n, sizeof *c->keys);
    c->atoms = mm_calloc_array(n, sizeof *c->atoms);
    c->labels = mm_calloc_array(n, sizeof *c->labels);
    c->label_ptr = mm_calloc_array(n, sizeof *c->label_ptr);
    c->time_ps = mm_calloc_array(n, sizeof *c->time_ps);
    c->has_time = mm_calloc_array(n, sizeof *c->has_time);
    if (!c->sph || !c->keys || !c->atoms || !c->labels || !c->label_ptr || !c->time_ps
        || !c->has_time)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < n; i++) {
        mm_frame fr;
        int rc = mm_source_frame(src, k0 + i, &fr, err);
        if (!rc)
            rc = chunk_take(c, i, &fr, policy, err);
        mm_frame_release(&fr);
        if (rc)
            return rc;
        c->loaded = i + 1;
    }
    return MM_OK;
}

/* Frames [k0, k0 + n) of src into out: frames are read one after the other
 * and analysed in parallel.  A frame that fails to load stops the loading;
 * the frames before it are still analysed, so that an earlier frame's
 * analysis error wins over the later loading error. */
int mm_source_track_chunk(void *unused, mm_source *src, size_t k0, size_t n,
                          const mm_policy *policy, mm_tracking_frame *out, mm_err *err)
{
    (void)unused;
    chunk c;
    mm_err load_err;
    memset(&c, 0, sizeof c);
    c.n = n;
    int load = chunk_load(src, k0, policy, &c, &load_err);
    int rc = c.keys ? mm_tracking_analyze_probe(c.sph, (const uint64_t *const *)c.keys,
                                                c.label_ptr, c.loaded, policy->probe, out, err)
                    : MM_OK;
    if (!rc && load)
        rc = mm_err_set(err, load_err.code, "%s", load_err.msg);
    for (size_t i = 0; i < c.loaded && !rc; i++) {
        rc = mm_tracking_frame_keep_atoms(&out[i], c.atoms[i], c.labels[i], err);
        out[i].time_ps = c.time_ps[i];
        out[i].has_time = c.has_time[i];
    }
    chunk_free(&c);
    return rc;
}

/* Runs the frames of src through the stream chunk by chunk.  kept: NULL to
 * free each frame once the next is linked (the streaming run), else an
 * array of every frame that takes them over. */
static int run(mm_source *src, const mm_policy *policy, mm_tracking_stream *s,
               mm_source_progress_fn progress, void *ctx, mm_source_chunk_fn analyse,
               void *chunk_ctx, mm_tracking_frame *kept, mm_err *err)
{
    enum { CHUNK = MM_SOURCE_TRACK_CHUNK };
    size_t nf = mm_source_nframes(src);
    mm_tracking_frame *win = kept ? NULL : mm_calloc_array(CHUNK + 1, sizeof *win);
    int rc = kept || win ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; k < nf && !rc; k += CHUNK) {
        size_t end = k + CHUNK < nf ? k + CHUNK : nf;
        /* win[0] is the last frame of the previous chunk, which the linker
         * still borrows. */
        mm_tracking_frame *slot = kept ? kept + k : win + 1;
        rc = analyse(chunk_ctx, src, k, end - k, policy, slot, err);
        for (size_t i = 0; i < end - k && !rc; i++) {
            rc = mm_tracking_stream_add(s, &slot[i], err);
            if (!kept && i > 0)
                mm_tracking_frame_free(&slot[i - 1]);
            else if (!kept)
                mm_tracking_frame_free(&win[0]);
        }
        if (!kept) {
            for (size_t i = 0; i + 1 < end - k; i++)
                mm_tracking_frame_free(&slot[i]);
            win[0] = slot[end - k - 1];
            memset(&slot[end - k - 1], 0, sizeof slot[0]);
        }
        if (!rc && progress)
            progress(end, nf, ctx);
    }
    for (size_t i = 0; win && i <= CHUNK; i++)
        mm_tracking_frame_free(&win[i]);
    free(win);
    return rc;
}

int mm_source_track_stream(mm_source *src, const char *source, const mm_policy *policy,
                           const mm_track_opts *to, mm_source_progress_fn progress, void *ctx,
                           mm_tracking_sink sink, void *sink_ctx, mm_tracking_result **out,
                           mm_err *err)
{
    return mm_source_track_stream_chunks(src, source, policy, to, progress, ctx, NULL, NULL, sink,
                                         sink_ctx, out, err);
}

int mm_source_track_stream_chunks(mm_source *src, const char *source, const mm_policy *policy,
                                  const mm_track_opts *to, mm_source_progress_fn progress,
                                  void *ctx, mm_source_chunk_fn analyse, void *chunk_ctx,
                                  mm_tracking_sink sink, void *sink_ctx,
                                  mm_tracking_result **out, mm_err *err)
{
    mm_tracking_stream *s = NULL;
    int rc = mm_tracking_stream_create(source, policy->probe, to, sink, sink_ctx, &s, err);
    if (!rc)
        rc = run(src, policy, s, progress, ctx, analyse ? analyse : mm_source_track_chunk,
                 chunk_ctx, NULL, err);
    if (!rc)
        rc = mm_tracking_stream_finish(s, out, err);
    mm_tracking_stream_free(s);
    return rc;
}

int mm_source_track(mm_source *src, const char *source, const mm_policy *policy,
                    const mm_track_opts *to, mm_source_progress_fn progress, void *ctx,
                    mm_tracking_result **out, mm_err *err)
{
    size_t nf = mm_source_nframes(src);
    mm_tracking_frame *frames = mm_calloc_array(nf ? nf : 1, sizeof *frames);
    mm_tracking_stream *s = NULL;
    mm_tracking_result *r = NULL;
    int rc = frames ? mm_tracking_stream_create(source, policy->probe, to, NULL, NULL, &s, err)
                    : mm_err_set(err, MM_ENOMEM, "out of memory");
    if (!rc)
        rc = run(src, policy, s, progress, ctx, mm_source_track_chunk, NULL, frames, err);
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
