/* molmorph/track_out.h — where the CLI writes a tracking result
 * (core/tracking.h): the report (formats/report.h) and the PDB through
 * temporary files, the chart through the rendering plugin.  Shared by
 * `molmorph track` and `molmorph morph --track`. */
#ifndef MM_TRACK_OUT_H
#define MM_TRACK_OUT_H

#include "core/err.h"
#include "core/pbc.h"
#include "core/tracking.h"

/* Writes the PDB (when pdbpath) and the report (format 'j', 'c' or 't') to
 * outpath ('-' or NULL: stdout), each through a temporary file, and when
 * plotpath is given the chart of `molmorph plot` there. */
int mm_cli_track_write(const mm_tracking_result *rep, const char *outpath, const char *pdbpath,
                       const char *plotpath, int format, mm_err *err);

/* The same, the JSON report carrying "unwrapped" (mm_report_pbc_json) when
 * pbc says molecules were made whole across the periodic box. */
int mm_cli_track_write_pbc(const mm_tracking_result *rep, const mm_pbc_stats *pbc,
                           const char *outpath, const char *pdbpath, const char *plotpath,
                           int format, mm_err *err);

/* 'j', 'c' or 't' from a file name's extension. */
int mm_cli_track_format(const char *path);

#endif
