/* molmorph morph: match two conformations (names, sequence or shape), fit
 * the rigid part, and write an interpolated multi-model trajectory and a
 * JSON report. */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/clock.h"
#include "core/geomorph.h"
#include "core/match.h"
#include "core/morph.h"
#include "core/particles.h"
#include "core/tracking.h"
#include "formats/pairs.h"
#include "formats/pdb.h"
#include "formats/report.h"
#include "formats/xyz.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"
#include "molmorph/morph_cli.h"
#include "molmorph/track_out.h"

void mm_cli_help_morph(FILE *out)
{
    fprintf(out,
            "usage: molmorph morph A B [OPTIONS] [-o OUT.pdb|OUT.xyz] [--report OUT.json]\n\n"
            "Pairs the spheres of A and B, superposes A onto B on the largest part that\n"
            "moves as one body, and writes N frames from A to B: frame 1 is A, frame N is B\n"
            "(in B's coordinates); the rigid motion is interpolated as a rotation (slerp)\n"
            "plus a translation, each residue moves as a body, and bond lengths (covalent\n"
            "bonds inferred from A, and CA-CA) are restored in every frame.  One atom\n"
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
            "output:\n"
            "  --frames N         models in all, >= 2 (default 50)\n"
            "  -o, --output OUT   .pdb (default, also '-') or .xyz\n"
            "  --report OUT.json  the match and morph report\n"
            "  --lod K            shape: morph hierarchy level K's spheres instead of atoms\n"
            "  --progressive      refine the level of detail while morphing: frame 1 is A's\n"
            "                     coarse level (the first with <= 64 spheres, or --lod K)\n"
            "                     and each sphere geomorphs into its children down to the\n"
            "                     atoms of B at frame N; radii in the B-factor column\n"
            "  --track OUT        also track voids along the morph; OUT .json, .csv or text\n"
            "  --track-pdb OUT    the tracks as pseudo-atoms, one model per frame\n"
            "  --probe P, --model N, --chain IDS, --keep-water, --keep-hydrogens,\n"
            "  --format F, --frame K, --top TOP, --no-unwrap, -q   as for every command\n"
            "                     (both inputs)\n"
            "\nexample:\n"
            "  molmorph morph adk_closed.pdb adk_open.pdb --frames 50 -o adk.pdb --report r.json\n");
}

typedef struct morph_args {
    mm_cli_input_opts in;
    mm_match_opts mo;
    mm_morph_opts fo;
    const char *out, *report, *track, *track_pdb, *pairs_file;
    const char *pair_text[256];
    size_t npair_text;
    int lod, lod_set, progressive, no_timing, c4_set;
} morph_args;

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
    case '1': case '2': case '3': case '4': case 't':
        return weight_option(opt, arg, m);
    case 'o': m->out = arg; return 1;
    case 'r': m->report = arg; return 1;
    case 'k': m->track = arg; return 1;
    case 'K': m->track_pdb = arg; return 1;
    case 'f': m->pairs_file = arg; return 1;
    case 's': m->mo.scale = 1; return 1;
    case 'l': m->mo.local = 1; return 1;
    case 'T': m->no_timing = 1; return 1;
    case 'p':
        if (m->npair_text == 256)
            return mm_cli_usage("morph", "at most 256 --pair options"), -1;
        if (!mm_match_pair_wellformed(arg))
            return mm_cli_usage("morph", "--pair needs 'A:chain/resseq/name=B:chain/resseq/name', "
                                "not '%s'", arg), -1;
        m->pair_text[m->npair_text++] = arg;
        return 1;
    default:
        return mm_cli_input_option("morph", opt == 'X' ? 'K' : opt, arg, &m->in);
    }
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
        {"probe", required_argument, NULL, 'P'}, {"model", required_argument, NULL, 'M'},
        {"chain", required_argument, NULL, 'C'}, {"keep-water", no_argument, NULL, 'W'},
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
    if (optind != argc - 2)
        return mm_cli_usage("morph", "needs two inputs, A and B"), -1;
    return 0;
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

/* With radii_b, every frame's particle radii go in the B-factor column. */
static int write_trajectory(const char *path, const mm_particles *p, const mm_morph_result *r,
                            int radii_b, mm_err *err)
{
    mm_cli_out out;
    size_t n = path ? strlen(path) : 0;
    int xyz = n > 4 && !strcmp(path + n - 4, ".xyz");
    int rc = mm_cli_out_open(path, &out, err);
    if (rc)
        return rc;
    rc = xyz ? mm_xyz_write(out.f, p->atoms, p->n, r->xyz, r->frames, "molmorph morph", err)
             : mm_pdb_write_b(out.f, p->atoms, p->n, r->xyz, radii_b ? r->r : NULL, r->frames, 1,
                              err);
    return mm_cli_out_done(&out, rc, err);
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
    int rc = mm_tracking_particles(p, r, m->in.policy.probe, &to, &res, err);
    if (!rc)
        rc = mm_cli_track_write(res, m->track, m->track_pdb, NULL, mm_cli_track_format(m->track),
                                err);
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
    return mm_particles_from_atoms(a, b, res, p, err);
}

/* The morph of the particles; the global rotation turns about the rigid
 * part's centroid when the particles are atoms. */
static int atom_morph(const morph_args *m, const mm_match_result *res, const mm_particles *p,
                      mm_morph_input *in, mm_morph_result **mr, mm_err *err)
{
    mm_particles_morph_input(p, res, !(m->lod > 0 && !m->progressive), in);
    return mm_morph_run(in, &m->fo, mr, err);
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
    rc = rc ? rc : atom_morph(m, res, &p, &in, &mr, err);
    if (!rc && m->progressive)
        rc = mm_particles_progressive(res, sa->sph, sb->sph, &in, m->lod_set ? m->lod : -1, mr,
                                      &g, &t.hierarchy, err);
    t.frames = mm_clock_now() - t1 - t.hierarchy;
    double t2 = mm_clock_now();
    rc = rc ? rc : write_trajectory(m->out, &p, mr, m->progressive || m->lod > 0, err);
    if (!rc && m->track)
        rc = track_morph(m, &p, mr, err);
    t.writing = mm_clock_now() - t2;
    t.total = mm_clock_now() - t0;
    if (!rc && m->report) {
        json_t *o = mm_report_morph(pa, pb, res, mr, &p, g, m->no_timing ? NULL : &t);
        if (o && (sa->pbc.molecules || sb->pbc.molecules))
            json_object_set_new(o, "unwrapped", json_pack("{s:o,s:o}", "a",
                                                          mm_report_pbc_json(&sa->pbc), "b",
                                                          mm_report_pbc_json(&sb->pbc)));
        rc = o ? write_report(m->report, o, err) : mm_err_set(err, MM_ENOMEM, "out of memory");
        json_decref(o);
    }
    if (!rc && !m->in.quiet)
        fprintf(stderr, "molmorph morph: %s; %zu pairs, rigid part %zu atoms (RMSD %.2f Å), "
                "largest bond deviation %.3f Å\n", res->why, res->n, res->n_rigid, res->rmsd_rigid,
                mr->max_bond_dev > mr->max_ca_dev ? mr->max_bond_dev : mr->max_ca_dev);
    mm_geomorph_result_free(g);
    mm_morph_result_free(mr);
    mm_particles_free(&p);
    mm_match_result_free(res);
    free(pairs);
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
    mm_cli_side a, b;
    mm_err err;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    if ((r = load_side(argv[optind], &m.in, &a)))
        return r;
    if ((r = load_side(argv[optind + 1], &m.in, &b))) {
        mm_cli_side_free(&a);
        return r;
    }
    int rc = run(&m, argv[optind], argv[optind + 1], &a, &b, &err);
    mm_cli_side_free(&a);
    mm_cli_side_free(&b);
    return rc ? mm_cli_fail("morph", &err) : MM_CLI_EXIT_OK;
}
