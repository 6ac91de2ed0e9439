/* molmorph voids: the topology of the union of atom spheres (β0, β1, β2)
 * and every enclosed void, as a table, as JSON, and as PDB pseudo-atoms. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/tracking.h"
#include "core/voids.h"
#include "formats/cif.h"
#include "formats/report.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"
#include "molmorph/scene_script.h"

/* The default probe (Å): a void is a cavity that holds a water molecule,
 * as CASTp counts them (the library's default, core/voids.h). */
#define MM_CLI_VOIDS_PROBE MM_DEFAULT_PROBE

/* The voids of one structure with both volume models (MS at the probe of
 * the spheres): mm_tracking_frame_analyze with the probe. */
static int analyze(const mm_spheres *sph, const mm_mol *mol, const mm_selection *sel,
                   const char *label, double probe, mm_tracking_frame *tf, mm_err *err)
{
    uint64_t *keys = NULL;
    memset(tf, 0, sizeof *tf);
    int rc = mm_tracking_keys(mol, sel, &keys, err);
    if (!rc)
        rc = mm_track_analyze_probe(sph, keys, probe, &tf->topo, err);
    if (!rc)
        rc = mm_tracking_frame_keep(tf, mol, sel, label, err);
    free(keys);
    return rc;
}

void mm_cli_help_voids(FILE *out)
{
    fprintf(out,
            "usage: molmorph voids FILE [OPTIONS] [--json] [-o OUT] [--pdb OUT.pdb]\n\n"
            "Builds the zero alpha-shape of the atom spheres and reports the exact Betti\n"
            "numbers of their union (beta0 components, beta1 tunnels, beta2 enclosed voids)\n"
            "and each void: its exact volume and area (the empty space, not tetrahedra),\n"
            "clearance (radius of the largest ball found inside), centre (the centre of\n"
            "that ball) and lining atoms.  By default the probe is 1.4 Å, so a void is a\n"
            "cavity that holds a water molecule; --probe 0 takes the bare atom spheres.\n"
            "Volumes and areas come in two models, as CASTp: SA (solvent-accessible,\n"
            "the space of the probe's centre) and MS (molecular surface, the space the\n"
            "probe sweeps); at probe 0 they are equal.\n\n"
            "options:\n"
            "  --json             JSON instead of the table\n"
            "  -o, --output OUT   write the report to OUT ('-' = stdout): .json (JSON,\n"
            "                     as --json) or .txt (the table)\n"
            "  --pdb OUT.pdb      (or .pdb.gz, .cif, .cif.gz) the atoms plus one\n"
            "                     pseudo-atom per void (residue VOI, chain V, radius of\n"
            "                     equal volume in the B-factor column)\n"
            "  --pymol OUT.pml, --chimerax OUT.cxc\n"
            "                     a script that opens the --pdb output in PyMOL or\n"
            "                     ChimeraX: cartoon, voids as spheres of their radii\n"
            "  --probe P          add P Å to every radius (default 1.4 = water; 0 = the\n"
            "                     bare atom spheres)\n"
            MM_CLI_INPUT_HELP_NO_PROBE
            "\nexample:\n  molmorph voids 1ATP.pdb --json -o voids.json\n");
}

/* The atoms plus the void pseudo-atoms, to path. */
static int write_pdb(const char *path, const mm_mol *m, const mm_selection *sel,
                     const mm_frame_topo *t, mm_err *err)
{
    const mm_write_format *fmt;
    mm_write_file *w;
    FILE *f;
    int rc = mm_write_format_of(path, MM_WRITE_PDB_OR_CIF,
                                MM_WRITE_PDB, "--pdb", &fmt, err);
    if (!rc)
        rc = mm_write_file_open(path, fmt, mm_cli_out_hooks(), &w, &f, err);
    if (rc)
        return rc;
    rc = fmt->kind == MM_WRITE_CIF ? mm_report_voids_write_cif(f, m, sel, t, err)
                                   : mm_report_voids_write_pdb(f, m, sel, t, err);
    return mm_write_file_close(w, rc, err);
}

int mm_cli_cmd_voids(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"json", no_argument, NULL, 'j'}, {"output", required_argument, NULL, 'o'},
        {"pdb", required_argument, NULL, 'p'},
        {"pymol", required_argument, NULL, 400}, {"chimerax", required_argument, NULL, 401},
        MM_CLI_INPUT_LONGOPTS, {NULL, 0, NULL, 0}};
    mm_cli_input_opts in;
    int opt, r, as_json = 0;
    const char *outpath = NULL, *pdbpath = NULL, *scene[2] = {NULL, NULL};
    mm_cli_input_opts_default(&in);
    in.policy.probe = MM_CLI_VOIDS_PROBE;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (opt == 'h')
            return mm_cli_help_voids(stdout), MM_CLI_EXIT_OK;
        if (opt == 'j')
            as_json = 1;
        else if (opt == 'o')
            outpath = optarg;
        else if (opt == 'p')
            pdbpath = optarg;
        else if (opt == 400 || opt == 401)
            scene[opt - 400] = optarg;
        else if ((r = mm_cli_input_option("voids", opt, optarg, &in)) <= 0)
            return r < 0 ? MM_CLI_EXIT_USAGE : mm_cli_usage("voids", "unknown option");
    }
    if (optind != argc - 1)
        return mm_cli_usage("voids", "needs exactly one input FILE");
    const mm_write_format *of, *pf;
    if (mm_cli_out_format("voids", "-o", outpath, MM_WRITE_BIT(MM_WRITE_JSON)
                          | MM_WRITE_BIT(MM_WRITE_TEXT), as_json ? MM_WRITE_JSON : MM_WRITE_TEXT,
                          &of)
        || (pdbpath && mm_cli_out_format("voids", "--pdb", pdbpath, MM_WRITE_PDB_OR_CIF,
                                         MM_WRITE_PDB, &pf)))
        return MM_CLI_EXIT_USAGE;
    if ((scene[0] || scene[1]) && !pdbpath)
        return mm_cli_usage("voids", "--pymol and --chimerax open the --pdb output: give --pdb");
    if (mm_cli_scene_check("voids", scene[0], scene[1]))
        return MM_CLI_EXIT_USAGE;
    if (as_json && of->kind != MM_WRITE_JSON)
        return mm_cli_usage("voids", "--json with -o %s: a JSON report goes to a .json file",
                            outpath);
    as_json = of->kind == MM_WRITE_JSON;
    mm_mol *mol;
    mm_selection *sel;
    mm_spheres *sph;
    mm_tracking_frame tf;
    mm_err err;
    mm_cli_out out;
    memset(&out, 0, sizeof out);
    mm_pbc_stats pbc;
    if ((r = mm_cli_load_pbc("voids", argv[optind], &in, &mol, &sel, &sph, &pbc)))
        return r;
    int rc = analyze(sph, mol, sel, argv[optind], in.policy.probe, &tf, &err);
    if (!rc && pdbpath)
        rc = write_pdb(pdbpath, mol, sel, tf.topo, &err);
    mm_scene sc = {"molmorph voids", pdbpath, NULL, NULL, 1};
    for (int v = 0; v < 2 && !rc; v++)
        if (scene[v])
            rc = mm_cli_scene_write(scene[v], v ? MM_SCENE_CHIMERAX : MM_SCENE_PYMOL, &sc, &err);
    if (!rc)
        rc = mm_cli_out_open(outpath, &out, &err);
    if (!rc) {
        if (as_json) {
            json_t *o = mm_report_voids_json(argv[optind], &tf, in.policy.probe);
            if (o && pbc.molecules)
                json_object_set_new(o, "unwrapped", mm_report_pbc_json(&pbc));
            if (!o || mm_report_dump(o, out.f))
                rc = mm_err_set(&err, MM_EIO, "%s: write error", outpath ? outpath : "-");
            json_decref(o);
        } else {
            if (mm_report_voids_write_text(out.f, argv[optind], &tf, in.policy.probe))
                rc = mm_err_set(&err, MM_EIO, "%s: write error", outpath ? outpath : "-");
        }
        rc = mm_cli_out_done(&out, rc, &err);
    }
    mm_tracking_frame_free(&tf);
    mm_spheres_free(sph);
    mm_selection_free(sel);
    mm_mol_free(mol);
    return rc ? mm_cli_fail("voids", &err) : MM_CLI_EXIT_OK;
}
