#include "molmorph/track_out.h"

#include <jansson.h>
#include <string.h>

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
    if (pdbpath && !(rc = mm_cli_out_open(pdbpath, &out, err))) {
        rc = mm_cli_out_done(&out, mm_report_tracking_write_pdb(rep, out.f, err), err);
    }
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

/* The tracking report format implied by a file name: .json, .csv, else text. */
int mm_cli_track_format(const char *path)
{
    size_t n = path ? strlen(path) : 0;
    if (n > 5 && !strcmp(path + n - 5, ".json"))
        return 'j';
    if (n > 4 && !strcmp(path + n - 4, ".csv"))
        return 'c';
    return 't';
}
