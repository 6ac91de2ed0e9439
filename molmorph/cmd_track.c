/* molmorph track: voids and their topology frame by frame along a
 * trajectory, an ensemble or a morph, linked into tracks with events. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/tracking.h"
#include "core/voids.h"
#include "formats/source.h"
#include "formats/source_track.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"
#include "molmorph/scene_script.h"
#include "molmorph/mpi_track.h"
#include "molmorph/track_out.h"

void mm_cli_help_track(FILE *out)
{
    fprintf(out,
            "usage: molmorph track SOURCE... [OPTIONS] [--json|--csv] [-o OUT] [--pdb OUT.pdb]\n"
            "                      [--plot OUT.png]\n\n"
            "Computes beta0/beta1/beta2 and the voids of every frame and follows each void\n"
            "from frame to frame.  SOURCE is a multi-model PDB, a multi-frame XYZ, a DCD,\n"
            "XTC or TRR (with --top), several structure files, or a .txt list of them.  A\n"
            "continues a track when it shares most lining atoms with the track's void in the\n"
            "previous frame (overlap |A∩B|/min(|A|,|B|) >= --overlap).  A void nothing\n"
            "continues is judged at its own last centre: filled (vanishes), empty and\n"
            "outside (opens: now a pocket), or inside a void (continues / merges).  Events:\n"
            "appears, vanishes, opens, closes, reappears, splits / split_from, merges /\n"
            "absorbs.  Hysteresis: a track missing for up to --gap frames comes back when a\n"
            "void has nearly its lining (Jaccard >= 0.5).  Tracks joined by splits and\n"
            "merges (both present in 3 frames or more, lining residues Jaccard >= 0.5) form\n"
            "a cavity family; families and tracks are ranked by presence x mean SA volume x\n"
            "persistence (Å the probe may grow before the void fills).  The text opens with\n"
            "the top families, one paragraph each (MS and SA volume ranges); JSON and CSV\n"
            "keep every track, with both volume models per void.  Frames stream through\n"
            "in windows of 32 (memory does not grow with their number) on all cores; the\n"
            "output does not depend on either.\n\n"
            "options:\n"
            "  --json | --csv     JSON (frames and tracks) or CSV (one row per void per\n"
            "                     frame) instead of the text summary\n"
            "  -o, --output OUT   write the report to OUT ('-' = stdout): .json, .csv or\n"
            "                     .txt (text), by its extension\n"
            "  --pdb OUT.pdb      (or .pdb.gz, .cif, .cif.gz) one model per frame with one\n"
            "                     pseudo-atom per track (residue VOI, residue number =\n"
            "                     track id, radius of equal volume in the B-factor\n"
            "                     column; absent: occupancy 0, where last seen or, before\n"
            "                     it appears, where it first appears)\n"
            "  --pymol OUT.pml, --chimerax OUT.cxc\n"
            "                     a script that opens the source and the --pdb output in\n"
            "                     PyMOL or ChimeraX: frames as states, cartoon, tracks\n"
            "                     as spheres of their radii coloured by track id\n"
            "  --plot OUT.png     chart beta1, beta2 and void volumes against frame (as\n"
            "                     `molmorph plot` draws them)\n"
            "  --overlap F        lining overlap that continues a track (default 0.5)\n"
            "  --gap N            frames a track may be missing and still continue (default 3)\n"
            "  --top N            (a number) cavities the text shows (default 5)\n"
            "  --min-volume V, --min-frames N\n"
            "                     the text shows only cavities whose largest volume reaches V\n"
            "                     Å³ and that are present in N frames or more\n"
            "  --lineage OUT.dot  the families' splits and merges as a Graphviz graph\n"
            "  --top TOP          topology of a DCD, XTC or TRR (PDB, mmCIF, GRO or PSF; a\n"
            "                     name of digits alone is the count above)\n"
            "  --start A, --stop B, --step S\n"
            "                     track frames A, A+S, ... up to B (1-based, inclusive,\n"
            "                     as --frame counts: MDAnalysis' u.trajectory[A-1:B:S])\n"
            "  --select EXPR      keep only the atoms EXPR selects (README, Selections);\n"
            "                     per input: 'FILE{EXPR}', and in a list FILE@K for model\n"
            "                     or frame K of FILE\n"
            "  --no-unwrap        leave molecules broken across the periodic box\n"
            "  --probe P          Å added to every radius (default 1.4: cavities that hold a\n"
            "                     water; 0: every empty space between the atoms)\n"
            "  --keep-water, --keep-hydrogens, --chain IDS, --format F, -q\n"
            "\nexample:\n"
            "  molmorph track adk_dims.dcd --top adk_closed.pdb --top 5 --lineage t.dot\n");
}

static void progress(size_t done, size_t total, void *ctx)
{
    (void)ctx;
    int width = 40, fill = total ? (int)(width * done / total) : width;
    fprintf(stderr, "\rtrack [%.*s%*s] %zu/%zu frames", fill,
            "########################################", width - fill, "", done, total);
    if (done == total)
        fputc('\n', stderr);
}

/* Tracks every frame of src (with a progress bar on a terminal) and writes
 * the outputs. */
static int track_source(mm_source *src, const char *name, const mm_cli_input_opts *in,
                        const mm_track_opts *to, const mm_report_track_opts *ro,
                        const char *outpath, const char *pdbpath, const char *plotpath,
                        const char *lineage, int format, mm_cli_mpi *mpi, mm_err *err)
{
    int show = !in->quiet && isatty(STDERR_FILENO);
    mm_cli_track_paths paths = {outpath, pdbpath, plotpath, lineage};
    int rc = mm_cli_track_stream_chunks(src, name, &in->policy, to, ro, show ? progress : NULL,
                                        &paths, format, mpi ? mm_cli_mpi_chunk : NULL, mpi, err);
    if (!rc)
        mm_cli_source_note("track", name, src, in);
    return rc;
}

static int ends_with(const char *s, const char *tail)
{
    size_t n = strlen(s), k = strlen(tail);
    return n >= k && !strcmp(s + n - k, tail);
}

/* The viewer scripts: the protein is the one source a viewer opens itself
 * (a structure file, or a trajectory with its --top), when every frame of
 * it was tracked; otherwise the script shows the cavities alone. */
static int write_scenes(const char *const scene[2], const char *const *srcs, size_t nsrc,
                        const mm_cli_input_opts *in, const char *pdbpath, mm_err *err)
{
    static const char *const structures[] = {".pdb", ".pdb.gz", ".ent", ".cif", ".cif.gz"};
    mm_scene sc = {"molmorph track", NULL, NULL, pdbpath, 0};
    int whole = !in->start && !in->stop && !in->step;
    if (nsrc == 1 && whole && in->top) {
        sc.structure = in->top;
        sc.trajectory = srcs[0];
    }
    for (size_t k = 0; nsrc == 1 && whole && !in->top && k < 5; k++)
        if (ends_with(srcs[0], structures[k]))
            sc.structure = srcs[0];
    int rc = MM_OK;
    for (int v = 0; v < 2 && !rc; v++)
        if (scene[v])
            rc = mm_cli_scene_write(scene[v], v ? MM_SCENE_CHIMERAX : MM_SCENE_PYMOL, &sc, err);
    return rc;
}

/* A whole number written in digits only (--top 5; a topology file is not). */
static int is_count(const char *s)
{
    if (!*s || access(s, F_OK) == 0)
        return 0;
    for (; *s; s++)
        if (*s < '0' || *s > '9')
            return 0;
    return 1;
}

int mm_cli_cmd_track(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"json", no_argument, NULL, 'j'}, {"csv", no_argument, NULL, 'c'},
        {"output", required_argument, NULL, 'o'}, {"pdb", required_argument, NULL, 'p'},
        {"overlap", required_argument, NULL, 'v'},
        {"plot", required_argument, NULL, 'g'}, {"gap", required_argument, NULL, 'G'},
        {"min-volume", required_argument, NULL, 'V'}, {"min-frames", required_argument, NULL, 'F'},
        {"lineage", required_argument, NULL, 'L'},
        {"pymol", required_argument, NULL, 400}, {"chimerax", required_argument, NULL, 401},
        /* before the input options' --top: a count here, a topology file otherwise */
        {"top", required_argument, NULL, 'N'},
        MM_CLI_INPUT_LONGOPTS, {NULL, 0, NULL, 0}};
    mm_cli_input_opts in;
    mm_track_opts to;
    int opt, r, format = 't';
    const char *outpath = NULL, *pdbpath = NULL, *plotpath = NULL;
    mm_report_track_opts ro;
    const char *lineage = NULL, *scene[2] = {NULL, NULL};
    mm_cli_input_opts_default(&in);
    mm_track_opts_default(&to);
    mm_report_track_opts_default(&ro);
    /* What holds a water molecule, as CASTp counts cavities; --probe 0 for
     * every empty space between the balls. */
    in.policy.probe = MM_DEFAULT_PROBE;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (opt == 'h')
            return mm_cli_help_track(stdout), MM_CLI_EXIT_OK;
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
        } else if (opt == 'N' && is_count(optarg)) {
            ro.top = (size_t)strtoul(optarg, NULL, 10);
        } else if (opt == 'G' || opt == 'F') {
            if (!is_count(optarg))
                return mm_cli_usage("track", "--%s needs a whole number of frames, not '%s'",
                                    opt == 'G' ? "gap" : "min-frames", optarg);
            *(opt == 'G' ? &to.gap : &ro.min_frames) = (size_t)strtoul(optarg, NULL, 10);
        } else if (opt == 'V') {
            if (mm_cli_double(optarg, &ro.min_volume) || ro.min_volume < 0)
                return mm_cli_usage("track", "--min-volume needs a volume in Å³ >= 0");
        } else if (opt == 'L') {
            lineage = optarg;
        } else if (opt == 400 || opt == 401) {
            scene[opt - 400] = optarg;
        } else if ((r = mm_cli_input_option("track", opt == 'N' ? 'T' : opt, optarg, &in)) <= 0)
            return r < 0 ? MM_CLI_EXIT_USAGE : mm_cli_usage("track", "unknown option");
    }
    if (optind >= argc)
        return mm_cli_usage("track", "needs a SOURCE (trajectory, multi-model file or files)");
    if (in.frame)
        return mm_cli_usage("track", "--frame does not apply: track uses every frame");
    const mm_write_format *pf;
    if ((format = mm_cli_track_format("track", "-o", outpath, format == 't' ? 0 : format)) < 0
        || (pdbpath && mm_cli_out_format("track", "--pdb", pdbpath, MM_WRITE_PDB_OR_CIF,
                                         MM_WRITE_PDB, &pf)))
        return MM_CLI_EXIT_USAGE;
    if ((scene[0] || scene[1]) && !pdbpath)
        return mm_cli_usage("track", "--pymol and --chimerax open the --pdb output: give --pdb");
    if (mm_cli_scene_check("track", scene[0], scene[1]))
        return MM_CLI_EXIT_USAGE;
    mm_source *src = NULL;
    mm_atomsel *sel = NULL;
    mm_err err;
    if ((r = mm_cli_inputs_check("track", (const char *const *)argv + optind,
                                 (size_t)(argc - optind)))
        || (r = mm_cli_select_compile("track", in.select, "", &sel)))
        return r;
    in.policy.select = sel;
    /* Under mpirun, ranks > 0 analyse blocks of frames for rank 0, which
     * links them and writes (molmorph/mpi_track.h). */
    mm_cli_mpi *mpi = NULL;
    int rc = mm_cli_mpi_start(&mpi, &err);
    if (!rc)
        rc = mm_cli_source_open("track", (const char *const *)argv + optind,
                                (size_t)(argc - optind), &in, &src, &err);
    if (mpi && mm_cli_mpi_rank(mpi) > 0)
        rc = mm_cli_mpi_work(mpi, rc ? NULL : src, &in.policy, &err, &err);
    else if (!rc)
        rc = track_source(src, argv[optind], &in, &to, &ro, outpath, pdbpath, plotpath, lineage,
                          format, mpi, &err);
    if (!rc && !(mpi && mm_cli_mpi_rank(mpi) > 0))
        rc = write_scenes(scene, (const char *const *)argv + optind, (size_t)(argc - optind), &in,
                          pdbpath, &err);
    mm_cli_mpi_end(mpi);
    mm_source_free(src);
    mm_atomsel_free(sel);
    return rc ? mm_cli_fail("track", &err) : MM_CLI_EXIT_OK;
}
