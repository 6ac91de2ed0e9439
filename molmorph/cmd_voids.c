/* molmorph voids: the topology of the union of atom spheres (β0, β1, β2)
 * and every enclosed void, as a table, as JSON, and as PDB pseudo-atoms. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/voids.h"
#include "formats/pdb.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"
#include "molmorph/report.h"
#include "molmorph/track_out.h"

void mm_help_voids(FILE *out)
{
    fprintf(out,
            "usage: molmorph voids FILE [OPTIONS] [--json] [-o OUT] [--pdb OUT.pdb]\n\n"
            "Builds the zero alpha-shape of the atom spheres and reports the exact Betti\n"
            "numbers of their union (beta0 components, beta1 tunnels, beta2 enclosed voids)\n"
            "and each void: its exact volume and area (the empty space, not tetrahedra),\n"
            "clearance (radius of the largest ball found inside), centre (the centre of\n"
            "that ball) and lining atoms.  With --probe 1.4 a void is a cavity that holds\n"
            "a water molecule.\n\n"
            "options:\n"
            "  --json             JSON instead of the table\n"
            "  -o, --output OUT   write the report to OUT ('-' = stdout)\n"
            "  --pdb OUT.pdb      the atoms plus one pseudo-atom per void (residue VOI,\n"
            "                     chain V, radius of equal volume in the B-factor column)\n"
            MM_INPUT_HELP
            "\nexample:\n  molmorph voids 1ATP.pdb --probe 1.4 --json -o voids.json\n");
}

static double equal_volume_radius(double v)
{
    return cbrt(3.0 * v / (4.0 * M_PI));
}

static void print_table(FILE *f, const char *path, const mm_track_frame *tf, double probe)
{
    char res[4096];
    const mm_frame_topo *t = tf->topo;
    fprintf(f, "%s: %zu spheres, probe %.2f Å\n", path, t->n_spheres, probe);
    fprintf(f, "betti: b0 %ld (components), b1 %ld (tunnels), b2 %ld (voids)\n", t->betti[0],
            t->betti[1], t->betti[2]);
    if (t->n_voids)
        fprintf(f, "void  volume Å³  area Å²  clearance Å  centre                      lining residues\n");
    for (size_t v = 0; v < t->n_voids; v++) {
        const mm_void_summary *s = &t->voids[v];
        mm_report_lining_residues(tf->lining[v], s, res, sizeof res);
        fprintf(f, "%4zu  %9.2f  %7.2f  %11.2f  (%7.2f, %7.2f, %7.2f)  %s\n", v + 1, s->volume,
                s->area, s->clearance, s->centre[0], s->centre[1], s->centre[2], res);
    }
}

static json_t *voids_json(const char *path, const mm_track_frame *tf, double probe)
{
    const mm_frame_topo *t = tf->topo;
    json_t *voids = json_array();
    for (size_t v = 0; v < t->n_voids; v++)
        json_array_append_new(voids, mm_report_void_json(tf->lining[v], &t->voids[v], (int)v + 1, -1));
    return json_pack("{s:s,s:i,s:f,s:[i,i,i],s:o}", "file", path, "atoms", (int)t->n_spheres,
                     "probe", probe, "betti", (int)t->betti[0], (int)t->betti[1],
                     (int)t->betti[2], "voids", voids);
}

static int write_pdb(const char *path, const mm_mol *m, const mm_selection *sel,
                     const mm_frame_topo *t, mm_err *err)
{
    size_t n = sel->n + t->n_voids;
    mm_atom *atoms = mm_alloc_array(n, sizeof *atoms);
    mm_out out;
    if (!atoms)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    int top = 0;
    for (size_t i = 0; i < sel->n; i++) {
        atoms[i] = m->atoms[sel->atom[i]];
        top = atoms[i].serial > top ? atoms[i].serial : top;
    }
    for (size_t v = 0; v < t->n_voids; v++) {
        mm_report_void_atom(&atoms[sel->n + v], (int)v + 1, t->voids[v].centre,
                            equal_volume_radius(t->voids[v].volume), 1.0);
        atoms[sel->n + v].serial = top + (int)v + 1;
    }
    int rc = mm_out_open(path, &out, err);
    if (!rc) {
        rc = mm_pdb_write(out.f, atoms, n, NULL, 1, 0, err);
        rc = rc ? rc : mm_out_commit(&out, err);
        if (rc)
            mm_out_abort(&out);
    }
    free(atoms);
    return rc;
}

int mm_cmd_voids(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"json", no_argument, NULL, 'j'}, {"output", required_argument, NULL, 'o'},
        {"pdb", required_argument, NULL, 'p'},
        MM_INPUT_LONGOPTS, {NULL, 0, NULL, 0}};
    mm_input_opts in;
    int opt, r, as_json = 0;
    const char *outpath = NULL, *pdbpath = NULL;
    mm_input_opts_default(&in);
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (opt == 'h')
            return mm_help_voids(stdout), MM_EXIT_OK;
        if (opt == 'j')
            as_json = 1;
        else if (opt == 'o')
            outpath = optarg;
        else if (opt == 'p')
            pdbpath = optarg;
        else if ((r = mm_input_option("voids", opt, optarg, &in)) <= 0)
            return r < 0 ? MM_EXIT_USAGE : mm_cli_usage("voids", "unknown option");
    }
    if (optind != argc - 1)
        return mm_cli_usage("voids", "needs exactly one input FILE");
    mm_mol *mol;
    mm_selection *sel;
    mm_spheres *sph;
    mm_track_frame tf;
    mm_err err;
    mm_out out = {NULL, NULL, NULL};
    if ((r = mm_cli_load("voids", argv[optind], &in, &mol, &sel, &sph)))
        return r;
    uint64_t *keys = mm_report_keys(mol, sel);
    memset(&tf, 0, sizeof tf);
    int rc = keys ? mm_track_analyze(sph, keys, &tf.topo, &err)
                  : mm_err_set(&err, MM_ENOMEM, "out of memory");
    if (!rc)
        rc = mm_track_frame_keep(&tf, mol, sel, argv[optind], &err);
    if (!rc && pdbpath)
        rc = write_pdb(pdbpath, mol, sel, tf.topo, &err);
    if (!rc)
        rc = mm_out_open(outpath, &out, &err);
    if (!rc) {
        if (as_json) {
            json_t *o = voids_json(argv[optind], &tf, in.policy.probe);
            if (mm_report_dump(o, out.f))
                rc = mm_err_set(&err, MM_EIO, "%s: write error", outpath ? outpath : "-");
            json_decref(o);
        } else {
            print_table(out.f, argv[optind], &tf, in.policy.probe);
        }
        rc = rc ? rc : mm_out_commit(&out, &err);
        if (rc)
            mm_out_abort(&out);
    }
    free(keys);
    mm_track_frame_free(&tf);
    mm_spheres_free(sph);
    mm_selection_free(sel);
    mm_mol_free(mol);
    return rc ? mm_cli_fail("voids", &err) : MM_EXIT_OK;
}
