/* molmorph plot: the tunnels, voids and void volumes of a tracking report
 * (`molmorph track --json`) against the frame, as two stacked line charts. */
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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
            "usage: molmorph plot REPORT.json -o OUT.png [--size WxH] [--tracks N]\n\n"
            "Charts a tracking report (`molmorph track --json`, `molmorph morph --track`)\n"
            "against the frame: on top beta1 (tunnels, blue) and beta2 (voids, red); below\n"
            "the total void volume (green) and the volumes of the N largest tracks (by\n"
            "their largest volume; purple, orange, brown, pink, olive, cyan; 0 where a\n"
            "track is absent).  Renders off screen (a private Xvfb without DISPLAY).\n\n"
            "options:\n"
            "  -o, --output OUT   the image (.png, .tif, ...; required)\n"
            "  --size WxH         pixels (default 800x600)\n"
            "  --tracks N         how many tracks to draw, 0 to %d (default 3)\n"
            "  --title T          title of the upper chart (default: the report's source)\n"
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
    int ntracks;
} series_data;

static void data_free(series_data *d)
{
    free(d->x);
    free(d->b1);
    free(d->b2);
    free(d->total);
    for (int i = 0; i < MAX_TRACKS; i++)
        free(d->track[i]);
}

/* The ids of the n largest tracks by max_volume (ties: smaller id first). */
static int pick_tracks(json_t *tracks, int want, series_data *d)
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
            double v = json_number_value(json_object_get(tr, "max_volume"));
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
        snprintf(title, tsize, "%s",
                 json_is_string(json_object_get(j, "source"))
                     ? json_string_value(json_object_get(j, "source")) : path);
    pick_tracks(json_object_get(j, "tracks"), want, d);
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
    return rc;
}

static int draw(const series_data *d, const char *title, int w, int h, unsigned char *rgba,
                mm_err *err)
{
    char names[MAX_TRACKS][32];
    mm_plot_series top[2] = {{"beta1 (tunnels)", d->nf, d->x, d->b1, kBeta1},
                             {"beta2 (voids)", d->nf, d->x, d->b2, kBeta2}};
    mm_plot_series low[1 + MAX_TRACKS] = {{"total void volume", d->nf, d->x, d->total, kTotal}};
    for (int k = 0; k < d->ntracks; k++) {
        snprintf(names[k], sizeof names[k], "track %ld", d->track_id[k]);
        mm_plot_series s = {names[k], d->nf, d->x, d->track[k], kTracks[k]};
        low[1 + k] = s;
    }
    int h1 = h / 2;
    mm_plot p1 = {title, "frame", "count", w, h1, 2, top, 2.0, 1, 1};
    mm_plot p2 = {"Void volumes", "frame", "volume (Å³)", w, h - h1, (size_t)(1 + d->ntracks),
                  low, 2.0, 1, 0};
    int rc = mm_plot_lines(&p1, rgba, err);
    return rc ? rc : mm_plot_lines(&p2, rgba + (size_t)w * h1 * 4, err);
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

int mm_cli_viz_plot_report(const json_t *report, const char *name, const char *outpath,
                       const mm_cli_viz_plot_opts *o, const mm_outfile_hooks *hooks, mm_err *err)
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
        rc = draw(&d, title, o->width, o->height, rgba, err);
    if (!rc)
        rc = mm_image_write_h(outpath, hooks, o->width, o->height, 4, rgba, err);
    mm_xvfb_stop(&x, NULL);
    free(rgba);
    data_free(&d);
    return rc;
}

static int plot_file(const char *path, const char *outpath, const mm_cli_viz_plot_opts *o,
                     const mm_outfile_hooks *hooks, mm_err *err)
{
    json_error_t je;
    json_t *j = json_load_file(path, 0, &je);
    if (!j && je.line < 1)  /* no line: the file itself could not be read */
        return mm_err_set(err, MM_EIO, "%s: %s", path, je.text);
    if (!j)
        return mm_err_set(err, MM_EPARSE, "%s:%d: %s", path, je.line, je.text);
    int rc = mm_cli_viz_plot_report(j, path, outpath, o, hooks, err);
    json_decref(j);
    return rc;
}

int mm_cli_viz_cmd_plot(int argc, char **argv, const mm_outfile_hooks *hooks)
{
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'}, {"size", required_argument, NULL, 'S'},
        {"tracks", required_argument, NULL, 't'}, {"title", required_argument, NULL, 'T'},
        {"help", no_argument, NULL, 'h'}, {NULL, 0, NULL, 0}};
    mm_cli_rscene_opts ro;
    mm_cli_viz_plot_opts po;
    int opt;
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
    int rc = plot_file(argv[optind], outpath, &po, hooks, &err);
    return rc ? mm_cli_fail("plot", &err) : MM_CLI_EXIT_OK;
}
