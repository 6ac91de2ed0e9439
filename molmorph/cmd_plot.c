/* molmorph plot: the tunnels, voids and void volumes of a tracking report
 * (`molmorph track --json`) against the frame, as two stacked line charts. */
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "core/alloc.h"
#include "molmorph/cli.h"
#include "molmorph/viz_commands.h"
#include "molmorph/render_scene.h"
#include "viz/image.h"
#include "viz/chart.h"

/* Series colours, documented in the help so that a reader (and the tests)
 * can tell the lines apart: tab10's blue, red, green, then purple, orange,
 * brown, pink, olive, cyan for the tracks. */
static const unsigned char kBeta1[3] = {31, 119, 180}, kBeta2[3] = {214, 39, 40},
                           kTotal[3] = {44, 160, 44};
static const unsigned char kTracks[][3] = {{148, 103, 189}, {255, 127, 14}, {140, 86, 75},
                                           {227, 119, 194}, {188, 189, 34}, {23, 190, 207}};
#define MAX_TRACKS 6

void mm_cli_viz_help_plot(FILE *out)
{
    fprintf(out,
            "usage: molmorph plot REPORT.json -o OUT.png|OUT.svg|OUT.pdf [--size WxH] [--tracks N]\n"
            "       [--cavities] [--title T]\n\n"
            "Charts a tracking report (`molmorph track --json`, `molmorph morph --track`)\n"
            "against the frame: on top beta1 (tunnels, blue) and beta2 (voids, red); below\n"
            "the total void volume (green) and the volumes of the N largest tracks (by\n"
            "their largest volume; purple, orange, brown, pink, olive, cyan; 0 where a\n"
            "track is absent).  Renders off screen (a private Xvfb without DISPLAY).\n\n"
            "options:\n"
            "  -o, --output OUT   the image (.png, .tif, ...; required)\n"
            "  --size WxH         pixels (default 800x600)\n"
            "  --tracks N         how many tracks to draw, 0 to %d (default 3)\n"
            "  --title T          title of the upper chart (default: the report's source\n"
            "                     file name)\n"
            "  --cavities         one chart: the volume of each of the N most significant\n"
            "                     cavities (--tracks N, default 5; by the report's rank,\n"
            "                     else volume summed over the frames)\n"
            "  The x axis is time (ps) for a trajectory with times, the structure names\n"
            "  for a list of files, else the frame.  OUT.svg and OUT.pdf are vector\n"
            "  output (VTK's GL2PS export).\n"
            "  -h, --help         this help\n"
            "\nexample:\n"
            "  molmorph track adk_dims.dcd --top adk_closed.pdb --probe 1.4 --json -o t.json\n"
            "  molmorph plot t.json -o t.png\n", MAX_TRACKS);
}

typedef struct series_data {
    size_t nf;
    double *x, *b1, *b2, *total;
    double *track[MAX_TRACKS];
    long track_id[MAX_TRACKS];
    char track_name[MAX_TRACKS][64];
    int ntracks;
    const char *x_title;   /* "frame", "time (ps)" or "structure" */
    const char **labels;   /* structure names (borrowed from the report) */
    int cavities;          /* 1: --cavities, tracks by significance */
} series_data;

static void data_free(series_data *d)
{
    free(d->x);
    free(d->b1);
    free(d->b2);
    free(d->total);
    free(d->labels);
    for (int i = 0; i < MAX_TRACKS; i++)
        free(d->track[i]);
}

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash && slash[1] ? slash + 1 : path;
}

/* A track's significance for --cavities: its "rank" (1 = most significant)
 * when the report has one, else its volume summed over the frames, which is
 * the mean volume times the frames present. */
static double significance(json_t *frames, json_t *tr, long id)
{
    json_t *rank = json_object_get(tr, "rank"), *fr, *v;
    size_t f, i;
    double sum = 0;
    if (json_is_integer(rank))
        return 1e300 / (1.0 + (double)json_integer_value(rank));
    json_array_foreach(frames, f, fr)
    {
        json_array_foreach(json_object_get(fr, "voids"), i, v)
        {
            if (json_integer_value(json_object_get(v, "track")) == id)
                sum += json_number_value(json_object_get(v, "volume"));
        }
    }
    return sum;
}

static void track_name(json_t *tr, long id, char *buf, size_t size)
{
    json_t *lin = json_object_get(tr, "lining_residues");
    int n = snprintf(buf, size, "track %ld", id);
    for (size_t k = 0; k < 2 && k < json_array_size(lin) && n > 0 && (size_t)n < size; k++)
        n += snprintf(buf + n, size - (size_t)n, "%s%s", k ? ", " : ": ",
                      json_string_value(json_array_get(lin, k)));
}

/* The ids of the n largest tracks by max_volume, or with --cavities the
 * most significant (ties: smaller id first). */
static int pick_tracks(json_t *tracks, json_t *frames, int want, series_data *d)
{
    d->ntracks = 0;
    for (int t = 0; t < want; t++) {
        long best = -1;
        double bv = -1;
        size_t i;
        json_t *tr;
        json_array_foreach(tracks, i, tr)
        {
            long id = (long)json_integer_value(json_object_get(tr, "id"));
            double v = d->cavities ? significance(frames, tr, id)
                                   : json_number_value(json_object_get(tr, "max_volume"));
            int taken = 0;
            for (int k = 0; k < d->ntracks; k++)
                taken |= d->track_id[k] == id;
            if (!taken && id > 0 && (v > bv || (v == bv && id < best))) {
                best = id;
                bv = v;
            }
        }
        if (best < 0)
            break;
        json_array_foreach(tracks, i, tr)
        {
            if (json_integer_value(json_object_get(tr, "id")) == best)
                track_name(tr, best, d->track_name[d->ntracks], sizeof d->track_name[0]);
        }
        d->track_id[d->ntracks++] = best;
    }
    return d->ntracks;
}

static int frame_values(json_t *fr, size_t f, series_data *d, const char *path, mm_err *err)
{
    json_t *betti = json_object_get(fr, "betti"), *voids = json_object_get(fr, "voids"), *v;
    json_t *num = json_object_get(fr, "frame");
    size_t i;
    if (!json_is_object(fr) || json_array_size(betti) != 3 ||
        !json_is_integer(json_array_get(betti, 1)) || !json_is_integer(json_array_get(betti, 2)))
        return mm_err_set(err, MM_EPARSE, "%s: frame %zu has no \"betti\": [b0, b1, b2]", path,
                          f + 1);
    if (voids && !json_is_array(voids))
        return mm_err_set(err, MM_EPARSE, "%s: frame %zu: \"voids\" is not a list", path, f + 1);
    d->x[f] = json_is_integer(num) ? (double)json_integer_value(num) : (double)(f + 1);
    d->b1[f] = (double)json_integer_value(json_array_get(betti, 1));
    d->b2[f] = (double)json_integer_value(json_array_get(betti, 2));
    json_array_foreach(voids, i, v)
    {
        json_t *vol = json_object_get(v, "volume");
        long track = (long)json_integer_value(json_object_get(v, "track"));
        if (!json_is_number(vol))
            return mm_err_set(err, MM_EPARSE, "%s: frame %zu: void %zu has no \"volume\"", path,
                              f + 1, i + 1);
        d->total[f] += json_number_value(vol);
        for (int k = 0; k < d->ntracks; k++)
            if (d->track_id[k] == track)
                d->track[k][f] += json_number_value(vol);
    }
    return MM_OK;
}

/* The bottom axis: time in ps when every frame has a "time_ps" and they
 * are not all equal (a trajectory), else the structures' names when every
 * frame's label is a file of its own (a list of structures), else frame. */
static int x_axis(json_t *frames, series_data *d, mm_err *err)
{
    size_t nf = d->nf, f;
    int times = nf > 1, names = nf > 1;
    for (f = 0; f < nf; f++) {
        json_t *fr = json_array_get(frames, f), *t = json_object_get(fr, "time_ps");
        json_t *l = json_object_get(fr, "label");
        times &= json_is_number(t) && (f == 0 || json_number_value(t) !=
                                       json_number_value(json_object_get(json_array_get(frames, 0), "time_ps")));
        names &= json_is_string(l) && !strchr(json_string_value(l), '#');
    }
    d->x_title = "frame";
    if (times) {
        d->x_title = "time (ps)";
        for (f = 0; f < nf; f++)
            d->x[f] = json_number_value(json_object_get(json_array_get(frames, f), "time_ps"));
        return MM_OK;
    }
    if (!names)
        return MM_OK;
    if (!(d->labels = mm_calloc_array(nf, sizeof *d->labels)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    d->x_title = "structure";
    for (f = 0; f < nf; f++) {
        d->labels[f] = base_name(json_string_value(json_object_get(json_array_get(frames, f), "label")));
        d->x[f] = (double)(f + 1);
    }
    return MM_OK;
}

/* The series of a parsed report; name (the report's file, or what the
 * caller calls it) goes into messages and is the title's last resort. */
static int report_series(const json_t *j, const char *path, int want, series_data *d,
                         char *title, size_t tsize, mm_err *err)
{
    json_t *frames = json_object_get(j, "frames");
    int rc = MM_OK;
    size_t nf = json_array_size(frames);
    if (!json_is_array(frames) || nf == 0)
        rc = mm_err_set(err, MM_EPARSE, "%s: no \"frames\" (is it a `molmorph track --json` "
                        "report?)", path);
    if (!rc && title[0] == '\0')
        snprintf(title, tsize, "%s%s",
                 base_name(json_is_string(json_object_get(j, "source"))
                               ? json_string_value(json_object_get(j, "source")) : path),
                 d->cavities ? ": cavity volumes" : "");
    pick_tracks(json_object_get(j, "tracks"), frames, want, d);
    d->nf = nf;
    d->x = mm_calloc_array(nf + 1, sizeof *d->x);
    d->b1 = mm_calloc_array(nf + 1, sizeof *d->b1);
    d->b2 = mm_calloc_array(nf + 1, sizeof *d->b2);
    d->total = mm_calloc_array(nf + 1, sizeof *d->total);
    int ok = d->x && d->b1 && d->b2 && d->total;
    for (int k = 0; k < d->ntracks; k++)
        ok &= (d->track[k] = mm_calloc_array(nf + 1, sizeof *d->track[k])) != NULL;
    if (!rc && !ok)
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t f = 0; f < nf && !rc; f++)
        rc = frame_values(json_array_get(frames, f), f, d, path, err);
    if (!rc)
        rc = x_axis(frames, d, err);
    return rc;
}

/* The default charts (counts above, volumes below), or with --cavities the
 * one chart of the significant cavities' volumes; raster into rgba or
 * vector (format) to path. */
static int draw(const series_data *d, const char *title, int w, int h, int format,
                const char *path, const mm_outfile_hooks *hooks, unsigned char *rgba,
                mm_err *err)
{
    mm_plot_series top[2] = {{"beta1 (tunnels)", d->nf, d->x, d->b1, kBeta1},
                             {"beta2 (voids)", d->nf, d->x, d->b2, kBeta2}};
    mm_plot_series low[1 + MAX_TRACKS] = {{"total void volume", d->nf, d->x, d->total, kTotal}};
    for (int k = 0; k < d->ntracks; k++) {
        mm_plot_series s = {d->track_name[k], d->nf, d->x, d->track[k], kTracks[k]};
        low[1 + k] = s;
    }
    int h1 = h / 2, xint = d->x_title[0] != 't';
    size_t nl = d->labels ? d->nf : 0;
    mm_plot p[2] = {
        {title, d->x_title, "count", w, h1, 2, top, 2.0, xint, 1, d->labels, nl},
        {"Void volumes", d->x_title, "volume (Å³)", w, h - h1, (size_t)(1 + d->ntracks), low,
         2.0, xint, 0, d->labels, nl}};
    if (d->cavities) {
        if (d->ntracks == 0)
            return mm_err_set(err, MM_EEMPTY, "the report has no cavity tracks to plot");
        mm_plot c = {title, d->x_title, "volume (Å³)", w, h, (size_t)d->ntracks, low + 1, 2.0,
                     xint, 0, d->labels, nl};
        return mm_plot_stack_h(&c, 1, format, path, hooks, rgba, err);
    }
    return mm_plot_stack_h(p, 2, format, path, hooks, rgba, err);
}

static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), k = strlen(ext);
    return n > k && strcasecmp(path + n - k, ext) == 0;
}

void mm_cli_viz_plot_opts_default(mm_cli_viz_plot_opts *o)
{
    mm_cli_rscene_opts ro;
    mm_cli_rscene_opts_default(&ro);
    o->width = ro.width;
    o->height = ro.height;
    o->ntracks = 3;
    o->title = NULL;
}

static int plot_report(const json_t *report, const char *name, const char *outpath,
                       const mm_cli_viz_plot_opts *o, int cavities,
                       const mm_outfile_hooks *hooks, mm_err *err)
{
    series_data d;
    mm_xvfb x;
    mm_cli_viz_plot_opts defaults;
    char title[256];
    if (!o) {
        mm_cli_viz_plot_opts_default(&defaults);
        o = &defaults;
    }
    memset(&d, 0, sizeof d);
    memset(&x, 0, sizeof x);
    d.cavities = cavities;
    int format = has_ext(outpath, ".svg") ? MM_PLOT_SVG : has_ext(outpath, ".pdf") ? MM_PLOT_PDF
                                                                                 : MM_PLOT_RASTER;
    snprintf(title, sizeof title, "%s", o->title ? o->title : "");
    if (o->ntracks < 0 || o->ntracks > MAX_TRACKS || o->width < 1 || o->height < 1)
        return mm_err_set(err, MM_EINVAL, "plot: needs a size of at least 1x1 and 0 to %d tracks",
                          MAX_TRACKS);
    unsigned char *rgba = NULL;
    int rc = report_series(report, name, o->ntracks, &d, title, sizeof title, err);
    if (!rc && !(rgba = mm_alloc_array(mm_size_mul((size_t)o->width, (size_t)o->height), 4)))
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    if (!rc)
        rc = mm_cli_rscene_display_start(&x, o->width, o->height, err);
    if (!rc)
        rc = draw(&d, title, o->width, o->height, format, outpath, hooks, rgba, err);
    if (!rc && format == MM_PLOT_RASTER)
        rc = mm_image_write_h(outpath, hooks, o->width, o->height, 4, rgba, err);
    mm_xvfb_stop(&x, NULL);
    free(rgba);
    data_free(&d);
    return rc;
}

int mm_cli_viz_plot_report(const json_t *report, const char *name, const char *outpath,
                       const mm_cli_viz_plot_opts *o, const mm_outfile_hooks *hooks, mm_err *err)
{
    return plot_report(report, name, outpath, o, 0, hooks, err);
}

static int plot_file(const char *path, const char *outpath, const mm_cli_viz_plot_opts *o,
                     int cavities, const mm_outfile_hooks *hooks, mm_err *err)
{
    json_error_t je;
    json_t *j = json_load_file(path, 0, &je);
    if (!j && je.line < 1)  /* no line: the file itself could not be read */
        return mm_err_set(err, MM_EIO, "%s: %s", path, je.text);
    if (!j)
        return mm_err_set(err, MM_EPARSE, "%s:%d: %s", path, je.line, je.text);
    int rc = plot_report(j, path, outpath, o, cavities, hooks, err);
    json_decref(j);
    return rc;
}

int mm_cli_viz_cmd_plot(int argc, char **argv, const mm_outfile_hooks *hooks)
{
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'}, {"size", required_argument, NULL, 'S'},
        {"tracks", required_argument, NULL, 't'}, {"title", required_argument, NULL, 'T'},
        {"cavities", no_argument, NULL, 'C'}, {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0}};
    mm_cli_rscene_opts ro;
    mm_cli_viz_plot_opts po;
    int opt, cavities = 0;
    const char *outpath = NULL;
    mm_cli_rscene_opts_default(&ro);
    mm_cli_viz_plot_opts_default(&po);
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:h", longopts, NULL)) != -1) {
        if (opt == 'h')
            return mm_cli_viz_help_plot(stdout), MM_CLI_EXIT_OK;
        if (opt == 'o')
            outpath = optarg;
        else if (opt == 'T')
            po.title = optarg;
        else if (opt == 'C')
            cavities = 1;
        else if (opt == 't') {
            if (mm_cli_int(optarg, 0, MAX_TRACKS, &po.ntracks))
                return mm_cli_usage("plot", "--tracks needs a count from 0 to %d", MAX_TRACKS);
        } else if (opt != 'S' || mm_cli_rscene_option("plot", opt, optarg, &ro))
            return opt == 'S' ? MM_CLI_EXIT_USAGE : mm_cli_usage("plot", "unknown option");
    }
    if (optind != argc - 1)
        return mm_cli_usage("plot", "needs exactly one REPORT.json");
    if (!outpath || !strcmp(outpath, "-"))
        return mm_cli_usage("plot", "needs -o OUT (an image file; not standard output)");
    po.width = ro.width;
    po.height = ro.height;
    mm_err err;
    mm_err_clear(&err);
    if (cavities && po.ntracks == 3)
        po.ntracks = 5;
    int rc = plot_file(argv[optind], outpath, &po, cavities, hooks, &err);
    return rc ? mm_cli_fail("plot", &err) : MM_CLI_EXIT_OK;
}
