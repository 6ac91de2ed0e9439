#include "molmorph/track_out.h"

#include <jansson.h>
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

static int write_report(const mm_tracking_result *rep, FILE *f, int format)
{
    return format == 'j' ? mm_report_tracking_write_json(rep, f)
         : format == 'c' ? mm_report_tracking_write_csv(rep, f)
                         : mm_report_tracking_write_text(rep, f);
}

int mm_cli_track_write(const mm_tracking_result *rep, const char *outpath, const char *pdbpath,
                       const char *plotpath, int format, mm_err *err)
{
    mm_cli_out out;
    int rc = MM_OK;
    if (pdbpath && !(rc = mm_cli_out_open(pdbpath, &out, err))) {
        int gz, cif = mm_cif_path(pdbpath, &gz);
        FILE *g = out.f;
        if (cif && gz)
            rc = mm_cif_gzip_open(out.f, &g, err);
        if (!rc)
            rc = cif ? mm_report_tracking_write_cif(rep, g, err)
                     : mm_report_tracking_write_pdb(rep, g, err);
        if (g && g != out.f && fclose(g) && !rc)
            rc = mm_err_set(err, MM_EIO, "%s: write error", pdbpath);
        rc = mm_cli_out_done(&out, rc, err);
    }
    if (!rc && !(rc = mm_cli_out_open(outpath, &out, err))) {
        rc = write_report(rep, out.f, format)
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
