/* molmorph/track_out.h — where the CLI writes a tracking result
 * (core/tracking.h): the report (formats/report.h) and the PDB through
 * temporary files, the chart through the rendering plugin.  Shared by
 * `molmorph track` and `molmorph morph --track`. */
#ifndef MM_TRACK_OUT_H
#define MM_TRACK_OUT_H

#include <stdio.h>

#include "core/err.h"
#include "core/pbc.h"
#include "core/tracking.h"
#include "formats/source.h"
#include "formats/report.h"
#include "formats/source_track.h"

/* Writes the PDB (when pdbpath) and the report (format 'j', 'c' or 't') to
 * outpath ('-' or NULL: stdout), each through a temporary file, and when
 * plotpath is given the chart of `molmorph plot` there. */
int mm_cli_track_write(const mm_tracking_result *rep, const char *outpath, const char *pdbpath,
                       const char *plotpath, int format, mm_err *err);

/* The report format ('j', 'c' or 't') of path: its extension (.json, .csv,
 * .txt), else (stdout, a device) flag ('j' --json, 'c' --csv, 0 neither:
 * text).  Another extension, or one that disagrees with the flag, is a
 * usage error (printed; -1).  what names the option in the message. */
int mm_cli_track_format(const char *cmd, const char *what, const char *path, int flag);

/* Writes a PDB output (.pdb or .pdb.gz, formats/write.h) with
 * write_pdb(rep, f, err), or an mmCIF one (.cif, .cif.gz) with write_cif,
 * through a temporary that the CLI commits at the end. */
int mm_cli_write_pdb_file(const char *path,
                          int (*write_pdb)(const mm_tracking_result *, FILE *, mm_err *),
                          int (*write_cif)(const mm_tracking_result *, FILE *, mm_err *),
                          const mm_tracking_result *rep, mm_err *err);

/* The same, the JSON report carrying "unwrapped" (mm_report_pbc_json) when
 * pbc says molecules were made whole across the periodic box. */
int mm_cli_track_write_pbc(const mm_tracking_result *rep, const mm_pbc_stats *pbc,
                           const char *outpath, const char *pdbpath, const char *plotpath,
                           int format, mm_err *err);

/* Where a streamed run writes: the report (NULL or '-': stdout), the
 * pseudo-atoms, the chart and the lineage DOT (each NULL: none). */
typedef struct mm_cli_track_paths {
    const char *out, *pdb, *plot, *lineage;
} mm_cli_track_paths;

/* Tracks every frame of src (named name) streaming: the report (format 'j',
 * 'c' or 't'; ro: what the text shows) and the pseudo-atoms are written as
 * the frames are linked, in memory independent of the number of frames
 * (the chart keeps every frame's JSON); the lineage at the end. */
int mm_cli_track_stream(mm_source *src, const char *name, const mm_policy *policy,
                        const mm_track_opts *to, const mm_report_track_opts *ro,
                        mm_source_progress_fn progress, const mm_cli_track_paths *paths,
                        int format, mm_err *err);

/* A streamed run fed frame by frame (`morph --track`, whose frames come
 * from the morph): mm_cli_tracker_open opens the outputs and the stream
 * (nframes: how many will come, for the JSON head), mm_cli_tracker_add
 * links a frame and writes it (f is taken over and freed once the next
 * frame is linked), mm_cli_tracker_close finishes the report (when rc is
 * MM_OK), commits or discards the outputs, frees t and returns the status. */
typedef struct mm_cli_tracker mm_cli_tracker;
int mm_cli_tracker_open(const char *name, double probe, const mm_track_opts *to,
                        const mm_cli_track_paths *paths, int format, size_t nframes,
                        mm_cli_tracker **out, mm_err *err);
int mm_cli_tracker_add(mm_cli_tracker *t, mm_tracking_frame *f, mm_err *err);
int mm_cli_tracker_close(mm_cli_tracker *t, int rc, mm_err *err);
/* The same with the frames' blocks analysed by chunk (NULL: here; see
 * mm_source_track_stream_chunks). */
int mm_cli_track_stream_chunks(mm_source *src, const char *name, const mm_policy *policy,
                               const mm_track_opts *to, const mm_report_track_opts *ro,
                               mm_source_progress_fn progress, const mm_cli_track_paths *paths,
                               int format, mm_source_chunk_fn chunk, void *chunk_ctx,
                               mm_err *err);

#endif
