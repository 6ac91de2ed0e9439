/* molmorph view: an interactive window on a structure or a trajectory, with
 * a time slider across frames, a level-of-detail slider across hierarchy
 * levels and atom picking. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "molmorph/cli.h"
#include "molmorph/viz_commands.h"
#include "molmorph/render_scene.h"
#include "viz/session.h"

static const char kKeys[] =
    "  n, Right       next frame\n"
    "  p, Left        previous frame\n"
    "  space          play / pause the trajectory\n"
    "  +, -           next (coarser) / previous (finer) hierarchy level\n";

void mm_cli_viz_help_view(FILE *out)
{
    fprintf(out,
            "usage: molmorph view SOURCE... [OPTIONS]\n\n"
            "Opens a window on a structure or a trajectory (a multi-model PDB such as a\n"
            "morph, a multi-frame XYZ, a DCD with --top, a list of files).  Left drag\n"
            "rotates, right drag or the wheel zooms, middle drag pans; a left click on an\n"
            "atom prints its chain, residue, number, atom name and serial.  The bottom\n"
            "slider moves through the frames, the right one through the levels of the\n"
            "sphere hierarchy (0 = atoms).  Keys (h prints them):\n%s"
            "  r              reset the view\n"
            "  h              help\n"
            "  q, Escape      quit\n\n"
            "options:\n" MM_CLI_RSCENE_HELP
            "  --fps F            playback rate (default 10)\n"
            "  --script 'EVENTS'  for tests and demos: events sent to the window once it\n"
            "                     is shown, one per 30 ms, space-separated: key names (n,\n"
            "                     p, plus, minus, h, q, Right, ...), pick:X,Y (a click at\n"
            "                     pixel X,Y from the top left), time:F (frame F), lod:K\n"
            MM_CLI_INPUT_HELP
            "\nWithout DISPLAY it stops (exit 2) unless --script is given; then the\n"
            "window opens on a private Xvfb.\n\nexample:\n  molmorph view adk_morph.pdb --color match\n",
            kKeys);
}

typedef struct view_state {
    mm_cli_rscene *r;
    size_t nframes, nlevels;
    int playing, rc;
    mm_err err;
} view_state;

/* Shows (frame, lod) and says so on stdout; a failure closes the window. */
static int go(view_state *v, long frame, long lod)
{
    size_t old_f = mm_cli_rscene_current_frame(v->r);
    int old_l = mm_cli_rscene_current_lod(v->r);
    frame = frame < 0 ? 0 : frame >= (long)v->nframes ? (long)v->nframes - 1 : frame;
    lod = lod < 0 ? 0 : lod >= (long)v->nlevels ? (long)v->nlevels - 1 : lod;
    if ((size_t)frame == old_f && (int)lod == old_l)
        return 0;
    if ((v->rc = mm_cli_rscene_show(v->r, (size_t)frame, (int)lod, &v->err)))
        return 1;
    mm_scene_set_sliders(mm_cli_rscene_scene(v->r), (double)frame + 1, (double)lod);
    if ((size_t)frame != old_f)
        printf("frame %ld/%zu\n", frame + 1, v->nframes);
    if ((int)lod != old_l)
        printf("level %ld/%zu\n", lod, v->nlevels - 1);
    fflush(stdout);
    return 0;
}

static long cur_frame(const view_state *v)
{
    return (long)mm_cli_rscene_current_frame(v->r);
}

static long cur_lod(const view_state *v)
{
    return mm_cli_rscene_current_lod(v->r);
}

static int on_key(void *user, mm_scene *s, const char *key)
{
    view_state *v = user;
    (void)s;
    if (!strcmp(key, "n") || !strcmp(key, "Right"))
        return go(v, cur_frame(v) + 1, cur_lod(v));
    if (!strcmp(key, "p") || !strcmp(key, "Left"))
        return go(v, cur_frame(v) - 1, cur_lod(v));
    if (!strcmp(key, "plus") || !strcmp(key, "equal") || !strcmp(key, "KP_Add"))
        return go(v, cur_frame(v), cur_lod(v) + 1);
    if (!strcmp(key, "minus") || !strcmp(key, "KP_Subtract"))
        return go(v, cur_frame(v), cur_lod(v) - 1);
    if (!strcmp(key, "space"))
        v->playing = !v->playing;
    return 0;
}

static int on_time(void *user, mm_scene *s, double t)
{
    view_state *v = user;
    (void)s;
    return go(v, lround(t) - 1, cur_lod(v));
}

static int on_lod(void *user, mm_scene *s, double l)
{
    view_state *v = user;
    (void)s;
    return go(v, cur_frame(v), lround(l));
}

static int on_tick(void *user, mm_scene *s)
{
    view_state *v = user;
    (void)s;
    if (!v->playing || v->nframes < 2)
        return 0;
    return go(v, (cur_frame(v) + 1) % (long)v->nframes, cur_lod(v));
}

static int on_pick(void *user, mm_scene *s, int layer, size_t index)
{
    view_state *v = user;
    char words[512];
    (void)s;
    if (mm_cli_rscene_describe(v->r, layer, index, words, sizeof words) == 0) {
        printf("pick: %s\n", words);
        fflush(stdout);
    }
    return 0;
}

static void on_help(void *user, const char *text)
{
    (void)user;
    fputs(text, stdout);
    fflush(stdout);
}

static int run(view_state *v, const mm_cli_input_opts *in, const mm_cli_rscene_opts *ro, double fps,
               const char *script, const char *title)
{
    mm_interact cb;
    mm_xvfb x;
    size_t first = in->frame ? (size_t)in->frame - 1 : 0;
    mm_interact_default(&cb);
    memset(&x, 0, sizeof x);
    size_t *all = mm_alloc_array(v->nframes, sizeof *all);
    int rc = all ? mm_cli_rscene_nlevels(v->r, &v->nlevels, &v->err)
                 : mm_err_set(&v->err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; all && k < v->nframes; k++)
        all[k] = k;
    if (!rc)
        rc = mm_cli_rscene_fit(v->r, all, v->nframes, ro->lod, &v->err);
    free(all);
    if (!rc)
        rc = mm_cli_rscene_display_start(&x, ro->width, ro->height, &v->err);
    if (!rc)
        rc = mm_cli_rscene_show(v->r, first, ro->lod, &v->err);
    cb.user = v;
    cb.on_key = on_key;
    cb.on_pick = on_pick;
    cb.on_help = on_help;
    cb.on_tick = on_tick;
    cb.tick_ms = (int)lround(1000.0 / fps);
    cb.help = kKeys;
    cb.title = title;
    cb.script = script;
    if (v->nframes > 1) {
        cb.on_time = on_time;
        cb.time_min = 1;
        cb.time_max = (double)v->nframes;
        cb.time_value = (double)first + 1;
    }
    if (v->nlevels > 1) {
        cb.on_lod = on_lod;
        cb.lod_max = (double)v->nlevels - 1;
        cb.lod_value = mm_cli_rscene_current_lod(v->r);
    }
    if (!rc) {
        printf("frame %zu/%zu\n", first + 1, v->nframes);
        fflush(stdout);
        rc = mm_scene_interact(mm_cli_rscene_scene(v->r), &cb, &v->err);
    }
    if (!rc)
        rc = v->rc;
    mm_cli_rscene_free(v->r);
    v->r = NULL;
    mm_xvfb_stop(&x, NULL);
    return rc;
}

int mm_cli_viz_cmd_view(int argc, char **argv, const mm_outfile_hooks *hooks)
{
    (void)hooks; /* view writes no file */
    static const struct option longopts[] = {
        {"fps", required_argument, NULL, 'f'}, {"script", required_argument, NULL, 'X'},
        MM_CLI_RSCENE_LONGOPTS, MM_CLI_INPUT_LONGOPTS, {NULL, 0, NULL, 0}};
    mm_cli_input_opts in;
    mm_cli_rscene_opts ro;
    int opt, r;
    double fps = 10;
    const char *script = NULL;
    mm_cli_input_opts_default(&in);
    mm_cli_rscene_opts_default(&ro);
    optind = 1;
    while ((opt = getopt_long(argc, argv, "qh", longopts, NULL)) != -1) {
        if (opt == 'h')
            return mm_cli_viz_help_view(stdout), MM_CLI_EXIT_OK;
        if (opt == 'X')
            script = optarg;
        else if (opt == 'f') {
            if (mm_cli_double(optarg, &fps) || fps <= 0 || fps > 100)
                return mm_cli_usage("view", "--fps needs a rate in (0, 100]");
        } else if (strchr("csvSLRA", opt)) {
            if (mm_cli_rscene_option("view", opt, optarg, &ro))
                return MM_CLI_EXIT_USAGE;
        } else if ((r = mm_cli_input_option("view", opt, optarg, &in)) <= 0)
            return r < 0 ? MM_CLI_EXIT_USAGE : mm_cli_usage("view", "unknown option");
    }
    if (optind >= argc)
        return mm_cli_usage("view", "needs a FILE or trajectory");
    if (mm_cli_rscene_check("view", &ro))
        return MM_CLI_EXIT_USAGE;
    if (in.policy.model > 1 && !in.frame)
        in.frame = in.policy.model;
    const char *display = getenv("DISPLAY");
    if ((!display || !*display) && !script) {
        fprintf(stderr, "molmorph view: no DISPLAY: a window on a private Xvfb is seen by "
                "nobody; run it where there is a display, or use `molmorph render`\n");
        return MM_CLI_EXIT_INPUT;
    }
    ro.interactive = 1;
    ro.need_levels = 1;
    view_state v;
    memset(&v, 0, sizeof v);
    mm_err_clear(&v.err);
    if ((r = mm_cli_rscene_open("view", (const char *const *)argv + optind, (size_t)(argc - optind),
                            &in, &ro, &v.r)))
        return r;
    v.nframes = mm_cli_rscene_nframes(v.r);
    char title[300];
    snprintf(title, sizeof title, "molmorph view: %s", argv[optind]);
    int rc = run(&v, &in, &ro, fps, script, title);
    return rc ? mm_cli_fail("view", &v.err) : MM_CLI_EXIT_OK;
}
