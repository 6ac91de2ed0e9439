/* molmorph track: voids and their topology frame by frame along a
 * trajectory, an ensemble or a morph, linked into tracks with events. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/alloc.h"
#include "core/voids.h"
#include "formats/pdb.h"
#include "formats/source.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"
#include "molmorph/report.h"
#include "molmorph/track_out.h"

void mm_help_track(FILE *out)
{
    fprintf(out,
            "usage: molmorph track SOURCE... [OPTIONS] [--json|--csv] [-o OUT] [--pdb OUT.pdb]\n"
            "                      [--plot OUT.png]\n\n"
            "Computes beta0/beta1/beta2 and the voids of every frame and follows each void\n"
            "from frame to frame.  SOURCE is a multi-model PDB, a multi-frame XYZ, a DCD\n"
            "(with --top), several structure files, or a .txt list of them.  A void\n"
            "continues a track when it shares most lining atoms with the track's void in the\n"
            "previous frame (overlap |A∩B|/min(|A|,|B|) >= --overlap); events: appears,\n"
            "vanishes (filled), opens (joins the exterior), closes (back after opening),\n"
            "splits / split_from, merges / absorbs.  Frames run on all cores; the output\n"
            "does not depend on their number.\n\n"
            "options:\n"
            "  --json | --csv     JSON (frames and tracks) or CSV (one row per void per\n"
            "                     frame) instead of the text summary\n"
            "  -o, --output OUT   write the report to OUT ('-' = stdout)\n"
            "  --pdb OUT.pdb      one MODEL per frame with one pseudo-atom per track\n"
            "                     (residue VOI, residue number = track id, radius of equal\n"
            "                     volume in the B-factor column; absent: occupancy 0)\n"
            "  --plot OUT.png     chart beta1, beta2 and void volumes against frame (as\n"
            "                     `molmorph plot` draws them)\n"
            "  --overlap F        lining overlap that continues a track (default 0.5)\n"
            "  --top TOP          topology for a DCD\n"
            "  --probe P, --keep-water, --keep-hydrogens, --chain IDS, --format F, -q\n"
            "\nexample:\n"
            "  molmorph track adk_dims.dcd --top adk_closed.pdb --probe 1.4 --json -o t.json\n");
}

/* Loads, selects and analyzes frames [k0, k1) of src; frames are read one
 * after the other and analyzed in parallel. */
static int run_chunk(mm_source *src, size_t k0, size_t k1, const mm_input_opts *in,
                     mm_track_frame *out, mm_err *err)
{
    size_t n = k1 - k0;
    mm_frame *fr = mm_calloc_array(n, sizeof *fr);
    mm_selection **sel = mm_calloc_array(n, sizeof *sel);
    mm_spheres **sph = mm_calloc_array(n, sizeof *sph);
    uint64_t **keys = mm_calloc_array(n, sizeof *keys);
    int rc = fr && sel && sph && keys ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < n && !rc; i++) {
        mm_policy p = in->policy;
        rc = mm_source_frame(src, k0 + i, &fr[i], err);
        p.model = fr[i].model;
        if (!rc)
            rc = mm_select(fr[i].mol, &p, &sel[i], err);
        if (!rc)
            rc = mm_select_spheres(fr[i].mol, sel[i], p.probe, &sph[i], NULL, 0, err);
        if (!rc && !(keys[i] = mm_report_keys(fr[i].mol, sel[i])))
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    if (!rc)
        rc = mm_track_analyze_frames(sph, (const uint64_t *const *)keys, n, out, err);
    for (size_t i = 0; i < n && !rc; i++)
        rc = mm_track_frame_keep(&out[i], fr[i].mol, sel[i], fr[i].label, err);
    for (size_t i = 0; fr && i < n; i++) {
        mm_frame_release(&fr[i]);
        if (sel)
            mm_selection_free(sel[i]);
        if (sph)
            mm_spheres_free(sph[i]);
        if (keys)
            free(keys[i]);
    }
    free(fr);
    free(sel);
    free(sph);
    free(keys);
    return rc;
}

static void progress(size_t done, size_t total, int show)
{
    if (!show)
        return;
    int width = 40, fill = total ? (int)(width * done / total) : width;
    fprintf(stderr, "\rtrack [%.*s%*s] %zu/%zu frames", fill,
            "########################################", width - fill, "", done, total);
    if (done == total)
        fputc('\n', stderr);
}

int mm_track_source(mm_source *src, const char *name, const mm_input_opts *in,
                    const mm_track_opts *to, const char *outpath, const char *pdbpath,
                    const char *plotpath, int format, mm_err *err)
{
    size_t nf = mm_source_nframes(src), chunk = 32;
    mm_track_frame *frames = mm_calloc_array(nf, sizeof *frames);
    int rc = frames ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    int show = !in->quiet && isatty(STDERR_FILENO);
    for (size_t k = 0; k < nf && !rc; k += chunk) {
        size_t end = k + chunk < nf ? k + chunk : nf;
        rc = run_chunk(src, k, end, in, frames + k, err);
        progress(end, nf, show && !rc);
    }
    if (!rc)
        rc = mm_track_finish(frames, nf, name, in->policy.probe, to, outpath, pdbpath, plotpath,
                             format, err);
    else
        for (size_t k = 0; frames && k < nf; k++)
            mm_track_frame_free(&frames[k]);
    free(frames);
    return rc;
}

int mm_cmd_track(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"json", no_argument, NULL, 'j'}, {"csv", no_argument, NULL, 'c'},
        {"output", required_argument, NULL, 'o'}, {"pdb", required_argument, NULL, 'p'},
        {"overlap", required_argument, NULL, 'v'},
        {"plot", required_argument, NULL, 'g'},
        MM_INPUT_LONGOPTS, {NULL, 0, NULL, 0}};
    mm_input_opts in;
    mm_track_opts to;
    int opt, r, format = 't';
    const char *outpath = NULL, *pdbpath = NULL, *plotpath = NULL;
    mm_input_opts_default(&in);
    mm_track_opts_default(&to);
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (opt == 'h')
            return mm_help_track(stdout), MM_EXIT_OK;
        if (opt == 'j' || opt == 'c')
            format = opt;
        else if (opt == 'o')
            outpath = optarg;
        else if (opt == 'p')
            pdbpath = optarg;
        else if (opt == 'g')
            plotpath = optarg;
        else if (opt == 'v') {
            if (mm_cli_double(optarg, &to.overlap) || to.overlap <= 0 || to.overlap > 1)
                return mm_cli_usage("track", "--overlap needs a fraction in (0, 1]");
        } else if ((r = mm_input_option("track", opt, optarg, &in)) <= 0)
            return r < 0 ? MM_EXIT_USAGE : mm_cli_usage("track", "unknown option");
    }
    if (optind >= argc)
        return mm_cli_usage("track", "needs a SOURCE (trajectory, multi-model file or files)");
    if (in.frame)
        return mm_cli_usage("track", "--frame does not apply: track uses every frame");
    mm_source *src = NULL;
    mm_err err;
    int rc = mm_source_open((const char *const *)argv + optind, (size_t)(argc - optind), in.top,
                            in.format, &src, &err);
    if (!rc)
        rc = mm_track_source(src, argv[optind], &in, &to, outpath, pdbpath, plotpath, format, &err);
    mm_source_free(src);
    return rc ? mm_cli_fail("track", &err) : MM_EXIT_OK;
}
