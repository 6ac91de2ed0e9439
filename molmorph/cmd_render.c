/* molmorph render: a structure to an image, a trajectory to an animated GIF,
 * a multi-page TIFF or a film strip, off screen (a private Xvfb when there
 * is no display). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "core/alloc.h"
#include "core/voids.h"
#include "molmorph/cli.h"
#include "molmorph/viz_commands.h"
#include "molmorph/render_scene.h"
#include "viz/image.h"

void mm_cli_viz_help_render(FILE *out)
{
    fprintf(out,
            "usage: molmorph render SOURCE... -o OUT.png|OUT.gif|OUT.tif|OUT.mp4|OUT.webm [OPTIONS]\n\n"
            "Draws the atoms as spheres (or the zero alpha-shape skeleton) off screen.  One\n"
            "frame gives one image (any format OpenImageIO writes: .png, .tif, .exr, .jpg,\n"
            ".gif); several frames (a multi-model PDB such as a morph, a multi-frame XYZ,\n"
            "a DCD, XTC or TRR with --top, a list of files) give an animated GIF, a multi-page TIFF, a movie\n"
            "(.mp4: H.264, .webm: VP9, through FFmpeg), or\n"
            "with --strip a film strip, all under one camera that holds every frame.  With\n"
            "no DISPLAY a private Xvfb runs for the duration of the command.\n\n"
            "options:\n"
            "  -o, --output OUT   the image, animation or strip (required)\n" MM_CLI_RSCENE_HELP
            "  --fps F            animation or movie frame rate (default 10)\n"
            "  --strip            lay the frames out side by side in one image\n"
            "  --columns C        frames per row of the strip (default: all up to 10, else 10)\n"
            "  --side-by-side     two inputs A B: A fitted onto B, both from one camera,\n"
            "                     in one image (A left, B right)\n"
            "  --cavities         every void and tunnel as a translucent surface (the space\n"
            "                     the probe sweeps: --probe, default 1.4), one colour and\n"
            "                     label (V1.., T1..) each; tunnels also show their\n"
            "                     centreline and a ball at the bottleneck; the protein\n"
            "                     as a cartoon unless --style spheres\n"
            "  --radii bfactor    sphere radii from the B-factor column where it is > 0\n"
            "                     (what `morph --progressive` writes); default element\n"
            "  SOURCE may be FILE@K (model or frame K) and 'FILE{SELECTION}'; each file of\n"
            "  a list carries its own (README, Selections)\n"
            MM_CLI_INPUT_HELP
            "\nexamples:\n"
            "  molmorph render adk_open.pdb --size 800x600 -o adk.png\n"
            "  molmorph render morph.pdb --color match -o morph.gif\n"
            "  molmorph render c60.pdb --style skeleton --view z -o c60.png\n"
            "  molmorph render adk_open.pdb --cavities -o adk_cavities.png\n");
}

typedef struct render_opts {
    const char *out;
    double fps;
    int strip, columns;
    const mm_outfile_hooks *hooks; /* the executable's output registry */
    int style_given, probe_given;
    int captions;                  /* 1: a strip of --strip (not --side-by-side) */  /* --style, --probe seen (for --cavities) */
} render_opts;

static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), k = strlen(ext);
    return n > k && strcasecmp(path + n - k, ext) == 0;
}

static int is_movie(const char *path)
{
    return has_ext(path, ".mp4") || has_ext(path, ".webm");
}

static int is_animation(const char *path)
{
    return has_ext(path, ".gif") || has_ext(path, ".tif") || has_ext(path, ".tiff") ||
           is_movie(path);
}

/* A strip holds every frame's pixels and then the whole mosaic in memory
 * before it is written, so its size is checked before anything renders:
 * at most 2 GiB of RGBA pixels (frames x width x height x 4 bytes). */
#define STRIP_MAX_BYTES ((double)(2u << 30))

static int check_strip(size_t n, int w, int h, mm_err *err)
{
    double bytes = (double)n * (double)w * (double)h * 4.0;
    if (bytes <= STRIP_MAX_BYTES)
        return MM_OK;
    return mm_err_set(err, MM_EINVAL, "a strip of %zu frames of %dx%d is %.1f GiB of pixels, over "
                      "the limit of %.0f GiB: use fewer frames (--frame) or a smaller --size",
                      n, w, h, bytes / (1u << 30), STRIP_MAX_BYTES / (1u << 30));
}

/* A strip's frames carry their place and source in the corner: "3/12
 * morph.pdb#3" (the frame's place in the strip and its source, without
 * the directory, so it fits the frame). */
static int strip_caption(mm_cli_rscene *r, size_t frame, size_t i, size_t n, mm_err *err)
{
    char text[320];
    const char *label = mm_cli_rscene_label(r), *slash = strrchr(label, '/');
    (void)frame;
    snprintf(text, sizeof text, "%zu/%zu %s", i + 1, n, slash ? slash + 1 : label);
    return mm_scene_set_caption(mm_cli_rscene_scene(r), text, err);
}

/* Renders frames[0..n-1] into the animation, the strip or the one image. */
static int render_frames(mm_cli_rscene *r, const size_t *frames, size_t n, int lod,
                         const render_opts *ro, int show, mm_err *err)
{
    int w, h;
    mm_scene *s = mm_cli_rscene_scene(r);
    mm_scene_size(s, &w, &h);
    size_t bytes = mm_size_mul(mm_size_mul((size_t)w, (size_t)h), 4);
    /* A movie is a movie even of one frame (no image writer takes .mp4). */
    int strip = ro->strip && n > 1, anim = (n > 1 || is_movie(ro->out)) && !strip;
    mm_anim *a = NULL;
    unsigned char **keep = strip ? mm_calloc_array(n, sizeof *keep) : NULL;
    unsigned char *px = mm_alloc_array(bytes, 1);
    int rc = px && (!strip || keep) ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    if (!rc && anim)
        rc = mm_anim_open_h(ro->out, ro->hooks, w, h, ro->fps, &a, err);
    for (size_t i = 0; i < n && !rc; i++) {
        rc = mm_cli_rscene_show(r, frames[i], lod, err);
        if (!rc && strip && ro->captions)
            rc = strip_caption(r, frames[i], i, n, err);
        if (!rc)
            rc = mm_scene_render_rgba(s, px, err);
        if (!rc && anim)
            rc = mm_anim_add(a, px, err);
        else if (!rc && strip && !(keep[i] = mm_alloc_array(bytes, 1)))
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        else if (!rc && strip)
            memcpy(keep[i], px, bytes);
        mm_cli_rscene_progress("render", i + 1, n, show && !rc);
    }
    int cols = ro->columns ? ro->columns : (n <= 10 ? (int)n : 10);
    if (!rc && anim) {
        rc = mm_anim_close(a, err);
        a = NULL;
    } else if (!rc && strip) {
        rc = mm_image_write_strip_h(ro->out, ro->hooks, w, h, n,
                                    (const unsigned char *const *)keep, cols, err);
    } else if (!rc) {
        rc = mm_image_write_h(ro->out, ro->hooks, w, h, 4, px, err);
    }
    mm_anim_free(a);
    for (size_t i = 0; keep && i < n; i++)
        free(keep[i]);
    free(keep);
    free(px);
    return rc;
}

static int parse(int argc, char **argv, mm_cli_input_opts *in, mm_cli_rscene_opts *ro, render_opts *o)
{
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'}, {"fps", required_argument, NULL, 'f'},
        {"strip", no_argument, NULL, 'x'}, {"columns", required_argument, NULL, 'n'},
        {"side-by-side", no_argument, NULL, 'y'}, {"radii", required_argument, NULL, 'b'},
        {"cavities", no_argument, NULL, 'k'},
        MM_CLI_RSCENE_LONGOPTS, MM_CLI_INPUT_LONGOPTS, {NULL, 0, NULL, 0}};
    int opt, r;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (opt == 'h')
            return mm_cli_viz_help_render(stdout), -2;
        if (opt == 'o')
            o->out = optarg;
        else if (opt == 'f') {
            if (mm_cli_double(optarg, &o->fps) || o->fps <= 0 || o->fps > 100)
                return mm_cli_usage("render", "--fps needs a rate in (0, 100]");
        } else if (opt == 'x')
            o->strip = 1;
        else if (opt == 'y')
            ro->side_by_side = 1;
        else if (opt == 'k')
            ro->cavities = 1;
        else if (opt == 'b') {
            if (strcmp(optarg, "element") && strcmp(optarg, "bfactor"))
                return mm_cli_usage("render", "--radii is element or bfactor, not '%s'", optarg);
            ro->radii_bfactor = optarg[0] == 'b';
        }
        else if (opt == 'n') {
            if (mm_cli_int(optarg, 1, 1000, &o->columns))
                return mm_cli_usage("render", "--columns needs a count from 1");
        } else if (strchr("csvSLRA", opt)) {
            o->style_given |= opt == 's';
            if (mm_cli_rscene_option("render", opt, optarg, ro))
                return MM_CLI_EXIT_USAGE;
        } else if ((o->probe_given |= opt == 'P',
                    r = mm_cli_input_option("render", opt, optarg, in)) <= 0)
            return r < 0 ? MM_CLI_EXIT_USAGE : mm_cli_usage("render", "unknown option");
    }
    if (optind >= argc)
        return mm_cli_usage("render", "needs a FILE or trajectory");
    if ((r = mm_cli_inputs_check("render", (const char *const *)argv + optind,
                                 (size_t)(argc - optind))))
        return r;
    if (ro->side_by_side && argc - optind != 2)
        return mm_cli_usage("render", "--side-by-side takes two inputs, A and B");
    if (ro->cavities && !o->style_given)
        ro->style = MM_CLI_RSTYLE_CARTOON;
    ro->cav_probe = o->probe_given && in->policy.probe > 0 ? in->policy.probe : MM_DEFAULT_PROBE;
    if (ro->cavities && o->probe_given && !(in->policy.probe > 0))
        return mm_cli_usage("render", "--cavities needs a probe above 0 (--probe)");
    o->captions = o->strip && !ro->side_by_side;
    if (ro->side_by_side) {
        o->strip = 1;
        o->columns = 2;
    }
    /* A GIF's 256 colours make jagged silhouettes stand out most. */
    if (o->out && has_ext(o->out, ".gif"))
        ro->antialias = 1;
    if (!o->out || !strcmp(o->out, "-"))
        return mm_cli_usage("render", "needs -o OUT (an image file; not standard output)");
    return mm_cli_rscene_check("render", ro) ? MM_CLI_EXIT_USAGE : 0;
}

int mm_cli_viz_cmd_render(int argc, char **argv, const mm_outfile_hooks *hooks)
{
    mm_cli_input_opts in;
    mm_cli_rscene_opts ro;
    render_opts o = {NULL, 10.0, 0, 0, hooks, 0, 0, 0};
    mm_cli_input_opts_default(&in);
    mm_cli_rscene_opts_default(&ro);
    int r = parse(argc, argv, &in, &ro, &o);
    if (r)
        return r == -2 ? MM_CLI_EXIT_OK : r;
    if (in.policy.model > 1 && !in.frame)
        in.frame = in.policy.model;
    mm_cli_rscene *rs = NULL;
    if ((r = mm_cli_rscene_open("render", (const char *const *)argv + optind, (size_t)(argc - optind),
                            &in, &ro, &rs)))
        return r;
    size_t n = in.frame ? 1 : mm_cli_rscene_nframes(rs);
    size_t *frames = mm_alloc_array(n, sizeof *frames);
    mm_err err;
    mm_xvfb x;
    mm_err_clear(&err);
    memset(&x, 0, sizeof x);
    int rc = frames ? MM_OK : mm_err_set(&err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < n && !rc; i++)
        frames[i] = in.frame ? (size_t)in.frame - 1 : i;
    if (!rc && n > 1 && !o.strip && !is_animation(o.out)) {
        free(frames);
        mm_cli_rscene_free(rs);
        return mm_cli_usage("render", "%zu frames need an animation (.gif, .tif, .mp4, .webm), --strip, or "
                            "--frame K for one of them", n);
    }
    if (!rc && n > 1 && o.strip)
        rc = check_strip(n, ro.width, ro.height, &err);
    if (!rc)
        rc = mm_cli_rscene_fit(rs, frames, n, ro.lod, &err);
    if (!rc)
        rc = mm_cli_rscene_display_start(&x, ro.width, ro.height, &err);
    if (!rc) {
        int show = !in.quiet && isatty(STDERR_FILENO) && n > 1;
        rc = render_frames(rs, frames, n, ro.lod, &o, show, &err);
    }
    mm_cli_rscene_free(rs);
    mm_xvfb_stop(&x, NULL);
    free(frames);
    return rc ? mm_cli_fail("render", &err) : MM_CLI_EXIT_OK;
}
