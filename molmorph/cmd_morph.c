/* molmorph morph: match two conformations (names, sequence or shape), fit
 * the rigid part, and write an interpolated multi-model trajectory and a
 * JSON report. */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/alloc.h"
#include "core/clock.h"
#include "core/geomorph.h"
#include "core/match.h"
#include "core/morph.h"
#include "core/morph_chain.h"
#include "core/particles.h"
#include "core/tracking.h"
#include "core/voids.h"
#include "formats/cif.h"
#include "formats/pairs.h"
#include "formats/pdb.h"
#include "formats/report.h"
#include "molmorph/scene_script.h"
#include "formats/xtc.h"
#include "formats/xyz.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"
#include "molmorph/morph_cli.h"
#include "molmorph/track_out.h"

void mm_cli_help_morph(FILE *out)
{
    fprintf(out,
            "usage: molmorph morph A B [OPTIONS] [-o OUT] [--report OUT.json]\n\n"
            "Pairs the spheres of A and B, superposes A onto B on the largest part that\n"
            "moves as one body, and writes N frames from A to B: frame 1 is A, frame N is B\n"
            "(in B's coordinates); the rigid motion is interpolated as a rotation (slerp)\n"
            "plus a translation, each residue moves as a body, and every frame is restored\n"
            "towards the ends' chemistry: bond lengths (covalent bonds inferred from A, and\n"
            "CA-CA), bond angles, peptide planarity, CA chirality, and a steric relief of\n"
            "non-bonded heavy atoms.  Each frame's quality (clashes, breaks, chirality,\n"
            "omega, angles, tau, Ramachandran) is reported beside linear interpolation's;\n"
            "ligands unpaired in A ride along with the residues binding them.  One atom\n"
            "record per pair in every model, named after A's atom; when one B atom is\n"
            "paired with several A atoms (shape matching), it appears under each A name.\n\n"
            "matching:\n"
            "  --match M          auto (default), names, sequence or shape; auto uses\n"
            "                     names when >= 90%% of the smaller side's atoms have a\n"
            "                     same-named partner, else sequence when both are polymers\n"
            "                     whose alignment covers >= 50%%, else shape\n"
            "  --w-geom C1        weight of the power distance (default 1)\n"
            "  --w-topo C2        weight of the beta1/beta2 dissimilarity (default 0)\n"
            "  --w-vol C3         weight of the volume difference (default 0)\n"
            "  --w-user C4        weight of the user pairs (default 0; 1 when pairs given)\n"
            "  --tolerance T      no pair whose weight exceeds T (default 0.5)\n"
            "  --pair 'A:chain/resseq/name=B:chain/resseq/name'   a pair that must hold\n"
            "                     (repeatable; chain may be empty: ':/12/CA=...')\n"
            "  --pairs FILE       such pairs, one per line\n"
            "  --scale            also fit a uniform scale\n"
            "  --local            shape: one rigid motion per coarse subtree (hinges)\n"
            "interpolation:\n"
            "  --method M         corkscrew (default): each domain a screw motion about its\n"
            "                     axis, hinges blended; residue: each residue a rigid body;\n"
            "                     linear: straight lines (all then restore bond lengths)\n"
            "  --stagger S        corkscrew: the domains start one after another, largest\n"
            "                     rotation first, each taking 1-S of the time (default 0.15)\n"
            "  --rate R           linear (default), ramp (slow start) or sinusoidal\n"
            "  --domains          find rigid domains and hinges (DynDom-like); printed and\n"
            "                     in the report (corkscrew always reports them)\n"
            "output:\n"
            "  --frames N         models in all, >= 2 (default 50)\n"
            "  -o, --output OUT   by its extension: .pdb (default, also '-'), .pdb.gz,\n"
            "                     .cif, .cif.gz, .xyz, or .dcd / .xtc with the atoms\n"
            "                     written beside it as OUT.pdb (the topology to load\n"
            "                     with it); PDB holds at most 9999 frames\n"
            "  --report OUT.json  the match and morph report\n"
            "  --pymol OUT.pml, --chimerax OUT.cxc\n"
            "                     a script that opens -o (and --track-pdb) in PyMOL or\n"
            "                     ChimeraX: frames as states, cartoon, tracks as spheres\n"
            "  --lod K            shape: morph hierarchy level K's spheres instead of atoms\n"
            "  --progressive      refine the level of detail while morphing: frame 1 is A's\n"
            "                     coarse level (the first with <= 64 spheres, or --lod K)\n"
            "                     and each sphere geomorphs into its children down to the\n"
            "                     atoms of B at frame N; radii in the B-factor column\n"
            "  --bfactor displacement   each residue's CA displacement A to B after the fit\n"
            "                     (Å) in the B-factor column of every model (colour by it)\n"
            "  --track OUT        also track voids along the morph as `track` does (probe 1.4\n"
            "                     unless --probe), frame by frame; OUT .json, .csv or .txt\n"
            "  --track-pdb OUT    the tracks as pseudo-atoms, one model per frame\n"
            "inputs:\n"
            "  A and B are FILE, FILE@K (model K of a multi-model file, frame K of a\n"
            "  trajectory) and 'FILE{SELECTION}' or 'FILE@K{SELECTION}' (README, Selections);\n"
            "  a name that exists as a file as written is always a file.\n"
            "  --select EXPR, --chain IDS   apply to both inputs (said on stderr)\n"
            "  --model/--frame   refused: write A@K B@K\n"
            "  --probe P, --keep-water, --keep-hydrogens, --format F, --top TOP,\n"
            "  --no-unwrap, -q\n"
            "                     as for every command (both inputs)\n"
            "\nexamples:\n"
            "  molmorph morph adk_closed.pdb adk_open.pdb --frames 50 -o adk.pdb --report r.json\n"
            "  molmorph morph nmr.pdb@1 nmr.pdb@5 -o m.pdb\n"
            "  molmorph morph 'x.pdb{chain A}' 'x.pdb{chain B}' -o ab.pdb\n"
            "  molmorph morph --top adk.pdb traj.dcd@1 traj.dcd@98 -o m.pdb\n");
}

typedef struct morph_args {
    mm_cli_input_opts in;
    mm_match_opts mo;
    mm_morph_opts fo;
    const char *out, *report, *track, *track_pdb, *pairs_file;
    const mm_write_format *out_fmt;
    int track_fmt;
    const char *pair_text[256];
    size_t npair_text;
    int lod, lod_set, progressive, no_timing, c4_set, bfactor_disp, probe_set;
    const char *scene[2]; /* --pymol, --chimerax */
} morph_args;

/* Long options without a letter. */
enum { OPT_METHOD = 300, OPT_RATE, OPT_DOMAINS, OPT_STAGGER, OPT_PYMOL, OPT_CHIMERAX };

static int weight_option(int opt, const char *arg, morph_args *m)
{
    double v;
    if (mm_cli_double(arg, &v) || v < 0)
        return mm_cli_usage("morph", "weights and the tolerance are numbers >= 0, not '%s'", arg), -1;
    switch (opt) {
    case '1': m->mo.c1 = v; break;
    case '2': m->mo.c2 = v; break;
    case '3': m->mo.c3 = v; break;
    case '4': m->mo.c4 = v; m->c4_set = 1; break;
    default: m->mo.tolerance = v; break;
    }
    return 1;
}

static int morph_option(int opt, const char *arg, morph_args *m)
{
    int k;
    switch (opt) {
    case 'm':
        if ((m->mo.mode = mm_match_mode_parse(arg)) < 0)
            return mm_cli_usage("morph", "--match is auto, names, sequence or shape"), -1;
        return 1;
    case 'n':
        if (mm_cli_int(arg, 2, 100000, &k))
            return mm_cli_usage("morph", "--frames needs a number from 2"), -1;
        m->fo.frames = (size_t)k;
        return 1;
    case 'L':
        if (mm_cli_int(arg, 0, 1000, &m->lod))
            return mm_cli_usage("morph", "--lod needs a level number from 0"), -1;
        m->lod_set = 1;
        return 1;
    case 'g': m->progressive = 1; return 1;
    case OPT_METHOD:
        if ((m->fo.method = mm_interp_method_parse(arg)) < 0)
            return mm_cli_usage("morph", "--method is corkscrew, residue or linear"), -1;
        return 1;
    case OPT_RATE:
        if ((m->fo.rate = mm_interp_rate_parse(arg)) < 0)
            return mm_cli_usage("morph", "--rate is linear, ramp or sinusoidal"), -1;
        return 1;
    case OPT_DOMAINS: m->fo.domains = 1; return 1;
    case OPT_STAGGER:
        if (mm_cli_double(arg, &m->fo.stagger) || !(m->fo.stagger >= 0 && m->fo.stagger < 1))
            return mm_cli_usage("morph", "--stagger is a number in [0, 1), not '%s'", arg), -1;
        return 1;
    case '1': case '2': case '3': case '4': case 't':
        return weight_option(opt, arg, m);
    case 'o': m->out = arg; return 1;
    case OPT_PYMOL: case OPT_CHIMERAX: m->scene[opt - OPT_PYMOL] = arg; return 1;
    case 'r': m->report = arg; return 1;
    case 'k': m->track = arg; return 1;
    case 'K': m->track_pdb = arg; return 1;
    case 'f': m->pairs_file = arg; return 1;
    case 's': m->mo.scale = 1; return 1;
    case 'l': m->mo.local = 1; return 1;
    case 'T': m->no_timing = 1; return 1;
    case 'B':
        if (strcmp(arg, "displacement"))
            return mm_cli_usage("morph", "--bfactor takes 'displacement'"), -1;
        m->bfactor_disp = 1;
        return 1;
    case 'p':
        if (m->npair_text == 256)
            return mm_cli_usage("morph", "at most 256 --pair options"), -1;
        if (!mm_match_pair_wellformed(arg))
            return mm_cli_usage("morph", "--pair needs 'A:chain/resseq/name=B:chain/resseq/name', "
                                "not '%s'", arg), -1;
        m->pair_text[m->npair_text++] = arg;
        return 1;
    default:
        m->probe_set |= opt == 'P';
        return mm_cli_input_option("morph", opt == 'X' ? 'K' : opt, arg, &m->in);
    }
}

/* --model and --frame would pick the same model of both inputs (a morph
 * of a model onto itself); the per-input form says which of each.
 * --select and --chain apply to both, which is what comparing, say, the
 * backbone of two structures needs; stderr says so. */
static int both_inputs(const morph_args *m, const char *a, const char *b)
{
    const mm_cli_input_opts *in = &m->in;
    if (in->given & (MM_CLI_GIVEN_MODEL | MM_CLI_GIVEN_FRAME)) {
        const char *opt = in->given & MM_CLI_GIVEN_MODEL ? "model" : "frame";
        int k = in->given & MM_CLI_GIVEN_MODEL ? in->policy.model : in->frame;
        return mm_cli_usage("morph", "--%s would apply to both inputs; give each its own model "
                            "or frame as FILE@K: molmorph morph %s@%d %s@K", opt, a, k, b), -1;
    }
    if (!in->quiet && in->select)
        fprintf(stderr, "molmorph morph: note: --select '%s' applies to both inputs (for one "
                "input only: 'FILE{%s}')\n", in->select, in->select);
    if (!in->quiet && in->policy.chains)
        fprintf(stderr, "molmorph morph: note: --chain %s applies to both inputs (for one input "
                "only: 'FILE{chain ID ...}')\n", in->policy.chains);
    return 0;
}

static int parse(int argc, char **argv, morph_args *m)
{
    static const struct option longopts[] = {
        {"match", required_argument, NULL, 'm'}, {"frames", required_argument, NULL, 'n'},
        {"output", required_argument, NULL, 'o'}, {"report", required_argument, NULL, 'r'},
        {"w-geom", required_argument, NULL, '1'}, {"w-topo", required_argument, NULL, '2'},
        {"w-vol", required_argument, NULL, '3'}, {"w-user", required_argument, NULL, '4'},
        {"tolerance", required_argument, NULL, 't'}, {"pair", required_argument, NULL, 'p'},
        {"pairs", required_argument, NULL, 'f'}, {"scale", no_argument, NULL, 's'},
        {"local", no_argument, NULL, 'l'}, {"lod", required_argument, NULL, 'L'},
        {"track", required_argument, NULL, 'k'}, {"track-pdb", required_argument, NULL, 'K'},
        {"no-timing", no_argument, NULL, 'T'}, {"progressive", no_argument, NULL, 'g'},
        {"bfactor", required_argument, NULL, 'B'},
        {"method", required_argument, NULL, OPT_METHOD},
        {"rate", required_argument, NULL, OPT_RATE}, {"domains", no_argument, NULL, OPT_DOMAINS},
        {"stagger", required_argument, NULL, OPT_STAGGER},
        {"pymol", required_argument, NULL, OPT_PYMOL},
        {"chimerax", required_argument, NULL, OPT_CHIMERAX},
        {"probe", required_argument, NULL, 'P'}, {"model", required_argument, NULL, 'M'},
        {"chain", required_argument, NULL, 'C'}, {"select", required_argument, NULL, MM_CLI_OPT_SELECT},
        {"keep-water", no_argument, NULL, 'W'},
        {"keep-hydrogens", no_argument, NULL, 'H'}, {"format", required_argument, NULL, 'F'},
        {"top", required_argument, NULL, 'Y'}, {"frame", required_argument, NULL, 'X'},
        {"quiet", no_argument, NULL, 'q'}, {"help", no_argument, NULL, 'h'},
        {"no-unwrap", no_argument, NULL, 'U'}, {NULL, 0, NULL, 0}};
    int opt, r;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (opt == 'h')
            return mm_cli_help_morph(stdout), 2;
        if (opt == 'Y') {
            /* --top: its usual letter is taken by --no-timing here */
            m->in.top = optarg;
            continue;
        }
        if ((r = morph_option(opt, optarg, m)) <= 0)
            return r < 0 ? -1 : (mm_cli_usage("morph", "unknown option"), -1);
    }
    if (optind > argc - 2)
        return mm_cli_usage("morph", "needs at least two inputs, A and B"), -1;
    if (optind < argc - 2 && (m->progressive || m->lod_set || m->npair_text || m->pairs_file))
        return mm_cli_usage("morph", "waypoints (more than two inputs) do not take --progressive, "
                            "--lod or user pairs"), -1;
    if (optind < argc - 2 && m->fo.frames < (size_t)(argc - optind))
        return mm_cli_usage("morph", "--frames must be at least the number of inputs"), -1;
    return both_inputs(m, argv[optind], argv[optind + 1]);
}

static int load_side(const char *path, const mm_cli_input_opts *in, mm_cli_side *s)
{
    return mm_cli_load_pbc("morph", path, in, &s->mol, &s->sel, &s->sph, &s->pbc);
}

static int user_pairs(morph_args *m, const mm_match_input *a, const mm_match_input *b,
                      size_t (**pairs)[2], size_t *n, mm_err *err)
{
    int rc = m->pairs_file ? mm_pairs_read(m->pairs_file, a, b, pairs, n, err) : MM_OK;
    for (size_t i = 0; !rc && i < m->npair_text; i++) {
        size_t (*np)[2] = mm_realloc_array(*pairs, *n + 1, sizeof *np);
        if (!np)
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        *pairs = np;
        if (!(rc = mm_match_parse_pair(m->pair_text[i], a, b, np[*n], err)))
            (*n)++;
    }
    if (!rc && *n && !m->c4_set)
        m->mo.c4 = 1;
    return rc;
}

/* Frame by frame into the writer of the output's extension; with radii_b,
 * every frame's particle radii go in the B-factor column. */
static int write_trajectory(const char *path, const mm_write_format *fmt, const mm_particles *p,
                            const mm_morph_result *r, int radii_b, mm_err *err)
{
    mm_write_traj *w = NULL;
    mm_write_traj_opts o = {r->frames, 1, "molmorph morph"};
    int rc = mm_write_traj_open(path, fmt, p->atoms, p->n, &o, mm_cli_out_hooks(), &w, err);
    for (size_t f = 0; !rc && f < r->frames; f++)
        rc = mm_write_traj_frame(w, r->xyz + 3 * f * p->n, radii_b ? r->r + f * p->n : NULL, err);
    if (rc) {
        mm_write_traj_discard(w);
        return rc;
    }
    return mm_write_traj_close(w, err);
}

/* Each particle's B-factor for --bfactor displacement: its residue's CA
 * distance A to B after the fit (the residue's largest when it has no CA),
 * as the report's "displacement" gives it. */
static void residue_displacement(const mm_particles *p, const mm_match_result *res, double *b)
{
    for (size_t k = 0, e; k < p->n; k = e) {
        const mm_atom *a = &p->atoms[k];
        double ca = -1, most = 0, x[3];
        for (e = k; e < p->n && p->atoms[e].resseq == a->resseq && p->atoms[e].icode == a->icode
                    && !strcmp(p->atoms[e].chain, a->chain); e++) {
            mm_xform_apply(&res->xf, p->a + 3 * e, x);
            double d = sqrt(pow(x[0] - p->b[3 * e], 2) + pow(x[1] - p->b[3 * e + 1], 2)
                            + pow(x[2] - p->b[3 * e + 2], 2));
            most = fmax(most, d);
            if (!strcmp(p->atoms[e].name, "CA"))
                ca = d;
        }
        for (size_t j = k; j < e; j++)
            b[j] = ca >= 0 ? ca : most;
    }
}

/* The streamed trajectory: each frame goes to the output's writer as it
 * comes (a progress bar on a terminal), with radii or displacements as
 * its B-factors. */
/* --track while the frames stream: each frame's voids go to the tracker
 * as the frame is made (memory does not grow with --frames). */
typedef struct live_track {
    mm_cli_tracker *t;
    const mm_particles *p;
    uint64_t *keys;
    double grow, probe;       /* Å added to the morph's radii; the probe */
} live_track;

typedef struct stream_out {
    mm_write_traj *w;
    int radii_b, show;
    const double *bfac;       /* per particle, or NULL */
    size_t frames;
    double t_writing;
    live_track *track;        /* or NULL */
} stream_out;

/* The probe --track uses: the morph's --probe when given, else
 * MM_DEFAULT_PROBE as `molmorph track` (the morph's own radii are then
 * bare, so the tracker grows them by the probe). */
static double track_probe(const morph_args *m)
{
    return m->probe_set ? m->in.policy.probe : MM_DEFAULT_PROBE;
}

static int live_open(const morph_args *m, const mm_particles *p, live_track *lt, mm_err *err)
{
    mm_track_opts to;
    mm_track_opts_default(&to);
    mm_cli_track_paths paths = {m->track, m->track_pdb, NULL, NULL};
    memset(lt, 0, sizeof *lt);
    lt->p = p;
    lt->probe = track_probe(m);
    lt->grow = lt->probe - m->in.policy.probe;
    int rc = mm_tracking_particle_keys(p, &lt->keys, err);
    if (!rc)
        rc = mm_cli_tracker_open("morph", lt->probe, &to, &paths, m->track_fmt, m->fo.frames,
                                 &lt->t, err);
    if (rc)
        free(lt->keys);
    return rc;
}

static int live_close(live_track *lt, int rc, mm_err *err)
{
    rc = mm_cli_tracker_close(lt->t, rc, err);
    free(lt->keys);
    return rc;
}

static int live_frame(live_track *lt, size_t f, const double *xyz, const double *r, mm_err *err)
{
    mm_tracking_frame fr;
    char label[64];
    snprintf(label, sizeof label, "frame %zu", f + 1);
    int rc = mm_tracking_particles_frame(lt->p, lt->keys, xyz, r, lt->grow, lt->probe, label, &fr,
                                         err);
    if (!rc)
        rc = mm_cli_tracker_add(lt->t, &fr, err);
    mm_tracking_frame_free(&fr);
    return rc;
}

static void progress(size_t done, size_t total)
{
    int width = 40, fill = total ? (int)(width * done / total) : width;
    fprintf(stderr, "\rmorph [%.*s%*s] %zu/%zu frames", fill,
            "########################################", width - fill, "", done, total);
    if (done == total)
        fputc('\n', stderr);
}

static int write_frame(void *user, size_t f, const double *xyz, const double *r, mm_err *err)
{
    stream_out *s = user;
    double t0 = mm_clock_now();
    int rc = mm_write_traj_frame(s->w, xyz, s->radii_b && r ? r : s->bfac, err);
    if (!rc && s->track)
        rc = live_frame(s->track, f, xyz, r, err);
    if (s->show)
        progress(f + 1, s->frames);
    s->t_writing += mm_clock_now() - t0;
    return rc;
}

/* The morph streamed to the output: memory does not grow with --frames. */
static int stream_morph(const morph_args *m, const mm_match_result *res, const mm_particles *p,
                        mm_morph_input *in, mm_morph_result **mr, double *t_writing, mm_err *err)
{
    stream_out s = {NULL, m->lod > 0, !m->in.quiet && isatty(STDERR_FILENO), NULL, m->fo.frames,
                    0, NULL};
    live_track lt;
    double *bfac = m->bfactor_disp ? mm_alloc_array(p->n ? p->n : 1, sizeof *bfac) : NULL;
    if (m->bfactor_disp && !bfac)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    if (bfac)
        residue_displacement(p, res, bfac);
    s.bfac = bfac;
    mm_particles_morph_input(p, res, !(m->lod > 0 && !m->progressive), in);
    mm_write_traj_opts o = {m->fo.frames, 1, "molmorph morph"};
    int rc = m->track ? live_open(m, p, &lt, err) : MM_OK;
    if (!rc && m->track)
        s.track = &lt;
    if (!rc)
        rc = mm_write_traj_open(m->out, m->out_fmt, p->atoms, p->n, &o, mm_cli_out_hooks(), &s.w,
                                err);
    if (!rc) {
        rc = mm_morph_stream(in, &m->fo, write_frame, &s, mr, err);
        if (rc)
            mm_write_traj_discard(s.w);
        else
            rc = mm_write_traj_close(s.w, err);
    }
    if (s.track)
        rc = live_close(&lt, rc, err);
    *t_writing = s.t_writing;
    free(bfac);
    return rc;
}

static int write_report(const char *path, json_t *o, mm_err *err)
{
    mm_cli_out out;
    int rc = mm_cli_out_open(path, &out, err);
    if (rc)
        return rc;
    rc = mm_report_dump(o, out.f) ? mm_err_set(err, MM_EIO, "%s: write error", path) : MM_OK;
    return mm_cli_out_done(&out, rc, err);
}

/* Voids along the morph, written as `molmorph track` writes them. */
static int track_morph(const morph_args *m, const mm_particles *p, const mm_morph_result *r,
                       mm_err *err)
{
    mm_tracking_result *res = NULL;
    mm_track_opts to;
    mm_track_opts_default(&to);
    double probe = track_probe(m), grow = probe - m->in.policy.probe;
    int rc = MM_OK;
    /* The progressive morph's radii (hierarchy spheres) grown by the probe. */
    double *rr = grow != 0 ? mm_alloc_array(mm_size_mul(r->frames, p->n + 1), sizeof *rr) : NULL;
    if (grow != 0 && !rr)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t f = 0; rr && f < r->frames; f++)
        for (size_t i = 0; i < p->n; i++)
            rr[f * p->n + i] = (r->r ? r->r[f * p->n + i] : p->ra[i]) + grow;
    mm_morph_result grown = *r;
    if (rr)
        grown.r = rr;
    rc = mm_tracking_particles(p, &grown, probe, &to, &res, err);
    free(rr);
    if (!rc)
        rc = mm_cli_track_write(res, m->track, m->track_pdb, NULL, m->track_fmt, err);
    mm_tracking_result_free(res);
    return rc;
}

/* The particles: the atom pairs, or with --lod K alone level K's pairs. */
static int make_particles(const morph_args *m, const mm_match_input *a,
                          const mm_match_input *b, const mm_match_result *res, mm_particles *p,
                          mm_err *err)
{
    if (m->lod > 0 && !m->progressive) {
        const mm_match_level *lv = mm_match_lod(res, (size_t)m->lod);
        return lv ? mm_particles_from_level(res, lv, p, err)
                  : mm_err_set(err, MM_EINVAL, "--lod %d needs --match shape and a level that "
                               "exists in A's hierarchy", m->lod);
    }
    int rc = mm_particles_from_atoms(a, b, res, p, err);
    /* the progressive morph geomorphs the match's pairs only: nothing carried */
    return rc ? rc : mm_particles_carry(a, b, res, !m->progressive, p, err);
}

/* The morph of the particles; the global rotation turns about the rigid
 * part's centroid when the particles are atoms. */
static int atom_morph(const morph_args *m, const mm_match_result *res, const mm_particles *p,
                      mm_morph_input *in, mm_morph_result **mr, mm_err *err)
{
    mm_particles_morph_input(p, res, !(m->lod > 0 && !m->progressive), in);
    return mm_morph_run(in, &m->fo, mr, err);
}

static void quality_text(const char *label, const mm_quality_row *q)
{
    fprintf(stderr, "molmorph morph: %s worst frame: %zu clashes < %.1f Å (closest %.2f Å), "
            "%zu CA breaks, %zu peptide breaks, %zu chirality inversions, omega %.1f° from planar "
            "(%.1f° beyond the ends), angles %.2f° mean beyond the ends (%zu > 10°), "
            "%zu tau outliers, Ramachandran disallowed %.1f%%\n", label, q->clashes,
            MM_QUALITY_CLASH, q->closest, q->ca_breaks, q->peptide_breaks,
            q->chirality_inversions, q->omega_max, q->omega_beyond, q->angle_mean_dev,
            q->angles_off10, q->tau_outliers, 100 * q->rama_disallowed);
}

/* Shape: one line per moving domain, and one when the global pose is
 * ambiguous (identical chains permuted score the same). */
static void shape_text(const mm_match_result *res)
{
    if (res->mode != MM_MATCH_SHAPE)
        return;
    for (size_t k = 1; k < res->n_parts; k++) {
        const mm_match_part *p = &res->parts[k];
        fprintf(stderr, "molmorph morph: shape domain %zu: %zu atoms, %.1f° against the core",
                k, p->atoms, p->angle_core);
        if (p->same_residue >= 0)
            fprintf(stderr, ", %.1f%% of its pairs in the same residue", 100 * p->same_residue);
        fputc('\n', stderr);
    }
    if (res->n_alternatives < 2)
        return;
    fprintf(stderr, "molmorph morph: warning: ambiguous pose: %zu poses score alike (",
            res->n_alternatives);
    for (size_t k = 0; k < res->n_alternatives; k++)
        fprintf(stderr, "%s%.3f at %.0f°", k ? ", " : "", res->alternatives[k].score,
                res->alternatives[k].angle);
    fprintf(stderr, "); kept the first\n");
}

/* The summary on stderr: the match, the largest bond deviation, the
 * quality of the morph and of linear interpolation, and a warning when the
 * inputs look unrelated. */
static void summary_text(const mm_match_result *res, const mm_morph_result *mr)
{
    char why[160];
    fprintf(stderr, "molmorph morph: %s; %zu pairs, rigid part %zu atoms (RMSD %.2f Å), "
            "largest bond deviation %.3f Å, CA RMSD %.2f Å\n", res->why, res->n, res->n_rigid,
            res->rmsd_rigid, mr->max_bond_dev > mr->max_ca_dev ? mr->max_bond_dev
            : mr->max_ca_dev, mr->ca_rmsd);
    shape_text(res);
    if (mr->quality) {
        quality_text("morph", &mr->worst);
        quality_text("linear", &mr->linear_worst);
    }
    double identity = res->mode == MM_MATCH_SEQUENCE ? res->seq_identity : -1;
    double rigid = res->n ? (double)res->n_rigid / (double)res->n : 0;
    if (mm_quality_unrelated(identity, res->rmsd_after, rigid, why, sizeof why))
        fprintf(stderr, "molmorph morph: warning: the inputs look unrelated: %s\n", why);
}

/* The interpolation method and rate, and the domains when found. */
static void add_interp_json(json_t *o, const mm_morph_opts *fo, const mm_morph_result *mr,
                            const mm_particles *p)
{
    json_object_set_new(o, "interpolation", json_pack("{s:s,s:s,s:f}", "method",
                        mm_interp_method_name(fo->method), "rate", mm_interp_rate_name(fo->rate),
                        "stagger", fo->method == MM_INTERP_CORKSCREW ? fo->stagger : 0.0));
    if (mr->domains)
        json_object_set_new(o, "domains", mm_report_domains_json(mr->domains, p->atoms));
}

static int run(morph_args *m, const char *pa, const char *pb, const mm_cli_side *sa,
               const mm_cli_side *sb, mm_err *err)
{
    mm_match_input ia = mm_cli_side_input(sa), ib = mm_cli_side_input(sb);
    size_t (*pairs)[2] = NULL, npairs = 0;
    mm_match_result *res = NULL;
    mm_morph_result *mr = NULL;
    mm_geomorph_result *g = NULL;
    mm_morph_input in;
    mm_particles p;
    mm_morph_times t = {0, 0, 0, 0};
    double t0 = mm_clock_now();
    memset(&p, 0, sizeof p);
    int rc = user_pairs(m, &ia, &ib, &pairs, &npairs, err);
    m->mo.user = (const size_t(*)[2])pairs;
    m->mo.n_user = npairs;
    rc = rc ? rc : mm_match(&ia, &ib, &m->mo, &res, err);
    rc = rc ? rc : make_particles(m, &ia, &ib, res, &p, err);
    double t1 = mm_clock_now();
    if (!m->progressive) {
        rc = rc ? rc : stream_morph(m, res, &p, &in, &mr, &t.writing, err);
        t.frames = mm_clock_now() - t1 - t.writing;
    } else {
        rc = rc ? rc : atom_morph(m, res, &p, &in, &mr, err);
        if (!rc && m->progressive)
            rc = mm_particles_progressive(res, sa->sph, sb->sph, &in, m->lod_set ? m->lod : -1,
                                          mr, &g, &t.hierarchy, err);
        t.frames = mm_clock_now() - t1 - t.hierarchy;
        double t2 = mm_clock_now();
        rc = rc ? rc : write_trajectory(m->out, m->out_fmt, &p, mr,
                                           m->progressive || m->lod > 0, err);
        if (!rc && m->track)
            rc = track_morph(m, &p, mr, err);
        t.writing = mm_clock_now() - t2;
    }
    t.total = mm_clock_now() - t0;
    if (!rc && m->report) {
        json_t *o = mm_report_morph(pa, pb, res, mr, &p, g, m->no_timing ? NULL : &t);
        if (o)
            add_interp_json(o, &m->fo, mr, &p);
        if (o && (sa->pbc.molecules || sb->pbc.molecules))
            json_object_set_new(o, "unwrapped", json_pack("{s:o,s:o}", "a",
                                                          mm_report_pbc_json(&sa->pbc), "b",
                                                          mm_report_pbc_json(&sb->pbc)));
        rc = o ? write_report(m->report, o, err) : mm_err_set(err, MM_ENOMEM, "out of memory");
        json_decref(o);
    }
    if (!rc && !m->in.quiet)
        summary_text(res, mr);
    if (!rc && !m->in.quiet && m->fo.domains && mr->domains)
        mm_report_domains_write_text(stderr, mr->domains, p.atoms);
    mm_geomorph_result_free(g);
    mm_morph_result_free(mr);
    mm_particles_free(&p);
    mm_match_result_free(res);
    free(pairs);
    return rc;
}

/* 1 when a and b name one existing file. */
static int same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev
        && sa.st_ino == sb.st_ino;
}

/* A DCD or XTC output writes its topology beside it (OUT.pdb), which must
 * not replace an input the user did not name as an output. */
static int check_topology(const morph_args *m, const char *pa, const char *pb)
{
    char top[4096];
    mm_err err;
    if (m->out_fmt->kind != MM_WRITE_DCD && m->out_fmt->kind != MM_WRITE_XTC)
        return 0;
    if (mm_write_topology_path(m->out, top, sizeof top, &err))
        return mm_cli_usage("morph", "%s", err.msg);
    if (same_file(top, pa) || same_file(top, pb))
        return mm_cli_usage("morph", "-o %s would write its topology to %s, which is an input; "
                            "choose another output name", m->out, top);
    return 0;
}

static int check_outputs(morph_args *m)
{
    const mm_write_format *f;
    if (mm_cli_out_format("morph", "-o", m->out, MM_WRITE_TRAJECTORIES, MM_WRITE_PDB, &m->out_fmt)
        || (m->report && mm_cli_out_format("morph", "--report", m->report,
                                           MM_WRITE_BIT(MM_WRITE_JSON), MM_WRITE_JSON, &f))
        || (m->track_pdb
            && mm_cli_out_format("morph", "--track-pdb", m->track_pdb,
                                 MM_WRITE_PDB_OR_CIF,
                                 MM_WRITE_PDB, &f)))
        return MM_CLI_EXIT_USAGE;
    if (m->out_fmt->kind == MM_WRITE_PDB && m->fo.frames > MM_PDB_MAX_MODELS)
        return mm_cli_usage("morph", "--frames %zu: a PDB file holds at most %d models; write "
                            "-o OUT.dcd or OUT.xtc (with its PDB topology beside it) or OUT.cif",
                            m->fo.frames, MM_PDB_MAX_MODELS);
    if (m->track && (m->track_fmt = mm_cli_track_format("morph", "--track", m->track, 0)) < 0)
        return MM_CLI_EXIT_USAGE;
    return 0;
}

/* The viewer scripts open files, so -o must name one. */
static int check_scenes(const morph_args *m)
{
    if ((m->scene[0] || m->scene[1]) && (!m->out || !strcmp(m->out, "-")))
        return mm_cli_usage("morph", "--pymol and --chimerax open the -o output: give -o FILE");
    return mm_cli_scene_check("morph", m->scene[0], m->scene[1]);
}

/* The scripts: the frames (a DCD or XTC onto the topology written beside
 * it) and the tracked cavities, when --track-pdb wrote them. */
static int write_scenes(const morph_args *m, mm_err *err)
{
    char top[4096];
    mm_scene sc = {"molmorph morph", m->out, NULL, m->track_pdb, 0};
    int rc = MM_OK;
    if (!m->scene[0] && !m->scene[1])
        return MM_OK;
    if (m->out_fmt->kind == MM_WRITE_DCD || m->out_fmt->kind == MM_WRITE_XTC) {
        if ((rc = mm_write_topology_path(m->out, top, sizeof top, err)))
            return rc;
        sc.structure = top;
        sc.trajectory = m->out;
    }
    for (int v = 0; v < 2 && !rc; v++)
        if (m->scene[v])
            rc = mm_cli_scene_write(m->scene[v], v ? MM_SCENE_CHIMERAX : MM_SCENE_PYMOL, &sc, err);
    return rc;
}

/* Where each particle's atom is in the next input, through r's pairs;
 * an atom without a partner there is an error. */
static int chain_next(const mm_match_result *r, const mm_cli_side *from, const mm_cli_side *to,
                      const char *path, size_t n, const size_t *cur, size_t *next, mm_err *err)
{
    size_t *map = mm_alloc_array(from->sph->n + 1, sizeof *map);
    if (!map)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < from->sph->n; i++)
        map[i] = (size_t)-1;
    for (size_t k = r->n; k-- > 0;)
        map[r->pairs[k].a] = r->pairs[k].b;
    int rc = MM_OK;
    for (size_t k = 0; k < n && !rc; k++)
        if ((next[k] = map[cur[k]]) == (size_t)-1 || next[k] >= to->sph->n)
            rc = mm_err_set(err, MM_EINVAL, "%s: waypoints need every morphed atom in every input; "
                            "sphere %zu of the previous input has no partner", path, cur[k]);
    free(map);
    return rc;
}

static json_t *waypoint_json(const char *a, const char *b, const mm_match_result *r,
                             const mm_morph_result *seg, const mm_particles *p)
{
    json_t *o = json_pack("{s:o,s:o,s:s,s:I,s:f,s:f}", "a", mm_report_text(a), "b",
                          mm_report_text(b), "match", mm_match_mode_name(r->mode), "frames",
                          (json_int_t)seg->frames, "rmsd_after", r->rmsd_after,
                          "max_bond_deviation", fmax(seg->max_bond_dev, seg->max_ca_dev));
    if (seg->domains)
        json_object_set_new(o, "domains", mm_report_domains_json(seg->domains, p->atoms));
    return o;
}

/* Each waypoint's particle positions: the first pair's atoms, followed
 * through every later match (chain_next).  wp[s] is 3 * n coordinates. */
static int waypoint_positions(size_t ns, char **paths, const mm_cli_side *sd,
                              mm_match_result **res, size_t n, double **wp, mm_err *err)
{
    size_t *cur = mm_alloc_array(n + 1, sizeof *cur), *next = mm_alloc_array(n + 1, sizeof *next);
    int rc = cur && next ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; !rc && k < n; k++) {
        cur[k] = res[0]->pairs[k].a;
        next[k] = res[0]->pairs[k].b;
    }
    for (size_t s = 0; !rc && s <= ns; s++) {
        if (s > 1) {
            memcpy(cur, next, n * sizeof *cur);
            rc = chain_next(res[s - 1], &sd[s - 1], &sd[s], paths[s], n, cur, next, err);
        }
        const size_t *idx = s == 0 ? cur : next;
        if (!rc && !(wp[s] = mm_alloc_array(n + 1, 3 * sizeof *wp[s])))
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        for (size_t k = 0; !rc && k < n; k++)
            memcpy(wp[s] + 3 * k, sd[s].sph->xyz + 3 * idx[k], 3 * sizeof *wp[s]);
    }
    free(cur);
    free(next);
    return rc;
}

/* The streamed waypoint frames: to the writer (and with --track to the
 * tracker) as they come. */
typedef struct waypoint_out {
    stream_out s;
    size_t n;
} waypoint_out;

static int waypoint_frame(void *user, size_t f, const double *xyz, const double *r, mm_err *err)
{
    waypoint_out *w = user;
    return write_frame(&w->s, f, xyz, r, err);
}

/* The path streamed into the output (core/morph_chain.h) and with --track
 * into the tracker: memory does not grow with --frames. */
static int waypoint_stream(const morph_args *m, const mm_morph_chain_input *ci,
                           const mm_particles *p, mm_morph_result **seg, mm_morph_result **all,
                           mm_err *err)
{
    waypoint_out w = {{NULL, 0, !m->in.quiet && isatty(STDERR_FILENO), NULL, m->fo.frames, 0,
                       NULL},
                      p->n};
    live_track lt;
    mm_write_traj_opts o = {m->fo.frames, 1, "molmorph morph"};
    int rc = m->track ? live_open(m, p, &lt, err) : MM_OK;
    if (!rc && m->track)
        w.s.track = &lt;
    if (!rc)
        rc = mm_write_traj_open(m->out, m->out_fmt, p->atoms, p->n, &o, mm_cli_out_hooks(),
                                &w.s.w, err);
    if (!rc) {
        rc = mm_morph_chain_stream(ci, &m->fo, waypoint_frame, &w, seg, all, err);
        if (rc)
            mm_write_traj_discard(w.s.w);
        else
            rc = mm_write_traj_close(w.s.w, err);
    }
    if (w.s.track)
        rc = live_close(&lt, rc, err);
    return rc;
}

/* The segments' morphs, chained and streamed by the library. */
static int waypoint_morphs(morph_args *m, size_t ns, char **paths, const mm_cli_side *sd,
                           mm_match_result **res, const mm_particles *p, mm_morph_result **all,
                           json_t *list, mm_err *err)
{
    double **wp = calloc(ns + 1, sizeof *wp);
    mm_xform *xf = mm_alloc_array(ns, sizeof *xf);
    mm_morph_result **seg = calloc(ns, sizeof *seg);
    int rc = wp && xf && seg ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    rc = rc ? rc : waypoint_positions(ns, paths, sd, res, p->n, wp, err);
    for (size_t s = 0; !rc && s < ns; s++)
        xf[s] = res[s]->xf;
    mm_morph_chain_input ci = {p->n, ns, (const double *const *)wp, xf, p->group, p->bonds,
                               p->nbonds, p->atoms};
    rc = rc ? rc : waypoint_stream(m, &ci, p, seg, all, err);
    for (size_t s = 0; !rc && s < ns; s++)
        json_array_append_new(list, waypoint_json(paths[s], paths[s + 1], res[s], seg[s], p));
    for (size_t s = 0; s <= ns && wp; s++)
        free(wp[s]);
    for (size_t s = 0; s < ns && seg; s++)
        mm_morph_result_free(seg[s]);
    free(wp);
    free(xf);
    free(seg);
    return rc;
}

/* `morph A B C ...`: each consecutive pair matched, the first pair's
 * particles carried through every input. */
static int run_waypoints(morph_args *m, size_t nin, char **paths, const mm_cli_side *sd,
                         mm_err *err)
{
    if (nin < 2)
        return mm_err_set(err, MM_EINVAL, "a morph needs at least 2 inputs");
    size_t ns = nin - 1;
    mm_match_result **res = calloc(ns, sizeof *res);
    mm_morph_result *all = NULL;
    json_t *list = json_array();
    mm_particles p;
    memset(&p, 0, sizeof p);
    int rc = res && list ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t s = 0; !rc && s < ns; s++) {
        mm_match_input ia = mm_cli_side_input(&sd[s]), ib = mm_cli_side_input(&sd[s + 1]);
        rc = mm_match(&ia, &ib, &m->mo, &res[s], err);
        if (!rc && s == 0)
            rc = mm_particles_from_atoms(&ia, &ib, res[0], &p, err);
    }
    rc = rc ? rc : waypoint_morphs(m, ns, paths, sd, res, &p, &all, list, err);
    if (!rc && m->report) {
        json_t *o = mm_report_morph(paths[0], paths[ns], res[0], all, &p, NULL, NULL);
        if (o) {
            add_interp_json(o, &m->fo, all, &p);
            json_object_set(o, "waypoints", list);
        }
        rc = o ? write_report(m->report, o, err) : mm_err_set(err, MM_ENOMEM, "out of memory");
        json_decref(o);
    }
    if (!rc && !m->in.quiet)
        fprintf(stderr, "molmorph morph: %zu inputs, %zu segments; %zu particles carried through, "
                "largest bond deviation %.3f Å\n", nin, ns, p.n,
                fmax(all->max_bond_dev, all->max_ca_dev));
    for (size_t s = 0; res && s < ns; s++)
        mm_match_result_free(res[s]);
    free(res);
    json_decref(list);
    mm_morph_result_free(all);
    mm_particles_free(&p);
    return rc;
}

int mm_cli_cmd_morph(int argc, char **argv)
{
    morph_args m;
    memset(&m, 0, sizeof m);
    mm_cli_input_opts_default(&m.in);
    mm_match_opts_default(&m.mo);
    mm_morph_opts_default(&m.fo);
    int r = parse(argc, argv, &m);
    if (r)
        return r == 2 ? MM_CLI_EXIT_OK : MM_CLI_EXIT_USAGE;
    if (m.track_pdb && !m.track)
        return mm_cli_usage("morph", "--track-pdb goes with --track");
    if (m.bfactor_disp && (m.progressive || m.lod > 0 || m.track))
        return mm_cli_usage("morph", "--bfactor displacement goes with an atom morph, not with "
                            "--progressive, --lod or --track");
    if ((r = check_outputs(&m)) || (r = check_scenes(&m)))
        return r;
    size_t nin = (size_t)(argc - optind);
    for (size_t i = 0; i + 1 < nin; i++)
        if ((r = check_topology(&m, argv[optind + (int)i], argv[optind + (int)i + 1])))
            return r;
    mm_cli_side *sd = calloc(nin, sizeof *sd);
    mm_err err;
    if (!sd)
        return mm_cli_usage("morph", "out of memory");
    for (size_t i = 0; i < nin && !r; i++)
        r = load_side(argv[optind + (int)i], &m.in, &sd[i]);
    int rc = MM_OK;
    if (!r)
        rc = nin == 2 ? run(&m, argv[optind], argv[optind + 1], &sd[0], &sd[1], &err)
                      : run_waypoints(&m, nin, argv + optind, sd, &err);
    for (size_t i = 0; i < nin; i++)
        mm_cli_side_free(&sd[i]);
    free(sd);
    if (r)
        return r;
    if (!rc)
        rc = write_scenes(&m, &err);
    return rc ? mm_cli_fail("morph", &err) : MM_CLI_EXIT_OK;
}
