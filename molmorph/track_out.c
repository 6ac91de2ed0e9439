#include "molmorph/track_out.h"

#include <jansson.h>
#include <stdlib.h>
#include <string.h>

#include "formats/cif.h"
#include "formats/report.h"
#include "molmorph/cli.h"
#include "molmorph/viz_commands.h"

/* Charts the report with the rendering plugin, in memory. */
static int plot_report(const mm_tracking_result *rep, const char *png, mm_err *err)
{
    json_t *o = mm_report_tracking_json(rep);
    int rc = o ? mm_cli_plot_report(o, rep->source, png, NULL, err)
               : mm_err_set(err, MM_ENOMEM, "out of memory");
    json_decref(o);
    return rc;
}

static int write_json(const mm_tracking_result *rep, const mm_pbc_stats *pbc, FILE *f)
{
    if (!pbc || !pbc->molecules)
        return mm_report_tracking_write_json(rep, f);
    json_t *o = mm_report_tracking_json(rep);
    if (o)
        json_object_set_new(o, "unwrapped", mm_report_pbc_json(pbc));
    int rc = o ? mm_report_dump(o, f) : -1;
    json_decref(o);
    return rc;
}

static int write_report(const mm_tracking_result *rep, const mm_pbc_stats *pbc, FILE *f,
                        int format)
{
    return format == 'j' ? write_json(rep, pbc, f)
         : format == 'c' ? mm_report_tracking_write_csv(rep, f)
                         : mm_report_tracking_write_text(rep, f);
}

int mm_cli_track_write(const mm_tracking_result *rep, const char *outpath, const char *pdbpath,
                       const char *plotpath, int format, mm_err *err)
{
    return mm_cli_track_write_pbc(rep, NULL, outpath, pdbpath, plotpath, format, err);
}

int mm_cli_track_write_pbc(const mm_tracking_result *rep, const mm_pbc_stats *pbc,
                           const char *outpath, const char *pdbpath, const char *plotpath,
                           int format, mm_err *err)
{
    mm_cli_out out;
    int rc = MM_OK;
    if (pdbpath)
        rc = mm_cli_write_pdb_file(pdbpath, mm_report_tracking_write_pdb,
                                   mm_report_tracking_write_cif, rep, err);
    if (!rc && !(rc = mm_cli_out_open(outpath, &out, err))) {
        rc = write_report(rep, pbc, out.f, format)
                 ? mm_err_set(err, MM_EIO, "%s: write error", outpath ? outpath : "-")
                 : MM_OK;
        rc = mm_cli_out_done(&out, rc, err);
    }
    if (!rc && plotpath)
        rc = plot_report(rep, plotpath, err);
    return rc;
}

int mm_cli_write_pdb_file(const char *path,
                          int (*write_pdb)(const mm_tracking_result *, FILE *, mm_err *),
                          int (*write_cif)(const mm_tracking_result *, FILE *, mm_err *),
                          const mm_tracking_result *rep, mm_err *err)
{
    const mm_write_format *fmt;
    mm_write_file *w;
    FILE *f;
    int rc = mm_write_format_of(path, MM_WRITE_PDB_OR_CIF,
                                MM_WRITE_PDB, "--pdb", &fmt, err);
    if (!rc)
        rc = mm_write_file_open(path, fmt, mm_cli_out_hooks(), &w, &f, err);
    if (rc)
        return rc;
    rc = fmt->kind == MM_WRITE_CIF ? write_cif(rep, f, err) : write_pdb(rep, f, err);
    return mm_write_file_close(w, rc, err);
}

int mm_cli_track_format(const char *cmd, const char *what, const char *path, int flag)
{
    static const unsigned reports = MM_WRITE_BIT(MM_WRITE_JSON) | MM_WRITE_BIT(MM_WRITE_CSV)
                                  | MM_WRITE_BIT(MM_WRITE_TEXT);
    mm_write_kind deflt = flag == 'j' ? MM_WRITE_JSON : flag == 'c' ? MM_WRITE_CSV : MM_WRITE_TEXT;
    const mm_write_format *fmt;
    if (mm_cli_out_format(cmd, what, path, reports, deflt, &fmt))
        return -1;
    int got = fmt->kind == MM_WRITE_JSON ? 'j' : fmt->kind == MM_WRITE_CSV ? 'c' : 't';
    if (flag && got != flag) {
        mm_cli_usage(cmd, "%s is %s, which disagrees with %s", path, fmt->name,
                     flag == 'j' ? "--json" : "--csv");
        return -1;
    }
    return got;
}

/* What the sink of a streamed run writes to: the report writer and, for
 * --plot, the frames' JSON (the chart needs every frame). */
typedef struct stream_out {
    mm_report_track_writer *w;
    json_t *plot_frames;
} stream_out;

static int stream_sink(void *ctx, const mm_tracking_result *r, const mm_tracking_frame *f,
                       size_t k, mm_err *err)
{
    stream_out *so = ctx;
    (void)r;
    if (so->plot_frames
        && json_array_append_new(so->plot_frames, mm_report_tracking_frame_json(f, k)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    return mm_report_track_frame(so->w, f, k, err);
}

/* Opens the PDB output (when pdbpath) as mm_cli_write_pdb_file does. */
static int open_pdb(const char *pdbpath, mm_write_file **pw, FILE **pf, int *cif, mm_err *err)
{
    const mm_write_format *fmt;
    int rc = mm_write_format_of(pdbpath, MM_WRITE_PDB_OR_CIF, MM_WRITE_PDB, "--pdb", &fmt, err);
    if (!rc)
        rc = mm_write_file_open(pdbpath, fmt, mm_cli_out_hooks(), pw, pf, err);
    if (!rc)
        *cif = fmt->kind == MM_WRITE_CIF;
    return rc;
}

/* The chart from the result and the frames' JSON kept for it. */
static int plot_streamed(const mm_tracking_result *res, json_t *frames, const char *png,
                         mm_err *err)
{
    json_t *o = mm_report_tracking_json(res);
    if (o)
        json_object_set(o, "frames", frames);
    int rc = o ? mm_cli_plot_report(o, res->source, png, NULL, err)
               : mm_err_set(err, MM_ENOMEM, "out of memory");
    json_decref(o);
    return rc;
}

/* The lineage DOT of res to path, through a temporary file. */
static int write_lineage(const mm_tracking_result *res, const char *path, mm_err *err)
{
    mm_cli_out out;
    int rc = mm_cli_out_open(path, &out, err);
    if (rc)
        return rc;
    rc = mm_report_track_write_dot(res, out.f) ? mm_err_set(err, MM_EIO, "%s: write error", path)
                                                : MM_OK;
    return mm_cli_out_done(&out, rc, err);
}

int mm_cli_track_stream(mm_source *src, const char *name, const mm_policy *policy,
                        const mm_track_opts *to, const mm_report_track_opts *ro,
                        mm_source_progress_fn progress, const mm_cli_track_paths *paths,
                        int format, mm_err *err)
{
    return mm_cli_track_stream_chunks(src, name, policy, to, ro, progress, paths, format, NULL,
                                      NULL, err);
}

int mm_cli_track_stream_chunks(mm_source *src, const char *name, const mm_policy *policy,
                               const mm_track_opts *to, const mm_report_track_opts *ro,
                               mm_source_progress_fn progress, const mm_cli_track_paths *paths,
                               int format, mm_source_chunk_fn chunk, void *chunk_ctx,
                               mm_err *err)
{
    stream_out so = {NULL, paths->plot ? json_array() : NULL};
    mm_tracking_result *res = NULL;
    mm_write_file *pw = NULL;
    FILE *pf = NULL;
    mm_cli_out out;
    int cif = 0, have_out = 0;
    int rc = paths->pdb ? open_pdb(paths->pdb, &pw, &pf, &cif, err) : MM_OK;
    if (!rc && !(rc = mm_cli_out_open(paths->out, &out, err)))
        have_out = 1;
    if (!rc)
        rc = mm_report_track_begin(out.f, format, pf, cif, name, policy->probe, to->overlap,
                                   mm_source_nframes(src), ro, &so.w, err);
    if (!rc)
        rc = mm_source_track_stream_chunks(src, name, policy, to, progress, NULL, chunk,
                                           chunk_ctx, stream_sink, &so, &res, err);
    mm_pbc_stats pbc;
    mm_source_pbc_stats(src, &pbc);
    if (!rc)
        rc = mm_report_track_end(so.w, res, &pbc, err);
    if (pw)
        rc = mm_write_file_close(pw, rc, err);
    if (have_out)
        rc = mm_cli_out_done(&out, rc, err);
    if (!rc && paths->lineage)
        rc = write_lineage(res, paths->lineage, err);
    if (!rc && paths->plot)
        rc = plot_streamed(res, so.plot_frames, paths->plot, err);
    mm_report_track_free(so.w);
    json_decref(so.plot_frames);
    mm_tracking_result_free(res);
    return rc;
}

struct mm_cli_tracker {
    stream_out so;
    mm_tracking_stream *s;
    mm_write_file *pw;
    FILE *pf;
    mm_cli_out out;
    int have_out;
    const char *lineage;
    mm_tracking_frame prev;  /* the frame the linker still borrows */
};

int mm_cli_tracker_open(const char *name, double probe, const mm_track_opts *to,
                        const mm_cli_track_paths *paths, int format, size_t nframes,
                        mm_cli_tracker **out, mm_err *err)
{
    mm_cli_tracker *t = calloc(1, sizeof *t);
    if (!t)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    int cif = 0;
    t->lineage = paths->lineage;
    int rc = paths->pdb ? open_pdb(paths->pdb, &t->pw, &t->pf, &cif, err) : MM_OK;
    if (!rc && !(rc = mm_cli_out_open(paths->out, &t->out, err)))
        t->have_out = 1;
    if (!rc)
        rc = mm_report_track_begin(t->out.f, format, t->pf, cif, name, probe, to->overlap, nframes,
                                   NULL, &t->so.w, err);
    if (!rc)
        rc = mm_tracking_stream_create(name, probe, to, stream_sink, &t->so, &t->s, err);
    if (rc)
        return mm_cli_tracker_close(t, rc, err);
    *out = t;
    return MM_OK;
}

int mm_cli_tracker_add(mm_cli_tracker *t, mm_tracking_frame *f, mm_err *err)
{
    int rc = mm_tracking_stream_add(t->s, f, err);
    mm_tracking_frame_free(&t->prev);
    t->prev = *f;
    memset(f, 0, sizeof *f);
    return rc;
}

int mm_cli_tracker_close(mm_cli_tracker *t, int rc, mm_err *err)
{
    mm_tracking_result *res = NULL;
    if (!rc)
        rc = mm_tracking_stream_finish(t->s, &res, err);
    if (!rc)
        rc = mm_report_track_end(t->so.w, res, NULL, err);
    if (t->pw)
        rc = mm_write_file_close(t->pw, rc, err);
    if (t->have_out)
        rc = mm_cli_out_done(&t->out, rc, err);
    if (!rc && t->lineage)
        rc = write_lineage(res, t->lineage, err);
    mm_report_track_free(t->so.w);
    mm_tracking_stream_free(t->s);
    mm_tracking_frame_free(&t->prev);
    mm_tracking_result_free(res);
    free(t);
    return rc;
}
