/* molmorph tunnels: the tunnels a probe passes through the union of atom
 * spheres (core/tunnels.h), ranked, as a table or as JSON. */
#include <stdio.h>
#include <string.h>

#include "core/tunnels.h"
#include "formats/report.h"
#include "formats/report_tunnels.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"

void mm_cli_help_tunnels(FILE *out)
{
    fprintf(out,
            "usage: molmorph tunnels FILE [OPTIONS] [--json] [-o OUT]\n\n"
            "Finds the tunnels a probe passes through the molecule: one per independent\n"
            "beta1 class of the union of the atom spheres inflated by the probe (a channel\n"
            "of free space through a handle of the molecule).  Each gets its bottleneck\n"
            "radius (the largest probe that passes, along the power diagram of the regular\n"
            "triangulation; exact for equal radii), its two openings on the convex hull,\n"
            "its centreline length (the shortest such loop, along power-diagram edges),\n"
            "the residues at its bottleneck and the residues lining it.  Ranked by\n"
            "bottleneck (widest first), then length.  The default probe here is 1.4 Å\n"
            "(water); --probe 0 counts every ring between touching atoms.\n\n"
            "options:\n"
            "  --json             JSON instead of the table\n"
            "  -o, --output OUT   write the report to OUT ('-' = stdout): .json (JSON,\n"
            "                     as --json) or .txt (the table)\n"
            "  --ring-tol T       Å: an atom is at the bottleneck when its surface is\n"
            "                     within T of the bottleneck probe (default 1.0)\n"
            MM_CLI_INPUT_HELP
            "\nexample:\n  molmorph tunnels 1ATP.pdb --probe 1.4 --json -o tunnels.json\n");
}

/* Runs the search on the loaded spheres and writes the report. */
static int run(const char *path, const mm_mol *mol, const mm_spheres *sph,
               const mm_tunnels_opts *o, const char *outpath, int as_json, mm_err *err)
{
    mm_tunnels *t = NULL;
    mm_cli_out out;
    memset(&out, 0, sizeof out);
    int rc = mm_tunnels_find_inflated(sph, o, &t, err);
    if (!rc)
        rc = mm_cli_out_open(outpath, &out, err);
    if (!rc) {
        int bad;
        if (as_json) {
            json_t *j = mm_report_tunnels_json(path, t, mol->atoms, sph->atom);
            bad = !j || mm_report_dump(j, out.f);
            json_decref(j);
        } else {
            bad = mm_report_tunnels_write_text(out.f, path, t, mol->atoms, sph->atom);
        }
        if (bad)
            rc = mm_err_set(err, MM_EIO, "%s: write error", outpath ? outpath : "-");
        rc = mm_cli_out_done(&out, rc, err);
    }
    mm_tunnels_free(t);
    return rc;
}

int mm_cli_cmd_tunnels(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"json", no_argument, NULL, 'j'}, {"output", required_argument, NULL, 'o'},
        {"ring-tol", required_argument, NULL, 'R'},
        MM_CLI_INPUT_LONGOPTS, {NULL, 0, NULL, 0}};
    mm_cli_input_opts in;
    mm_tunnels_opts to;
    int opt, r, as_json = 0;
    const char *outpath = NULL;
    mm_cli_input_opts_default(&in);
    mm_tunnels_opts_default(&to);
    in.policy.probe = to.probe;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (opt == 'h')
            return mm_cli_help_tunnels(stdout), MM_CLI_EXIT_OK;
        if (opt == 'j')
            as_json = 1;
        else if (opt == 'o')
            outpath = optarg;
        else if (opt == 'R') {
            if (mm_cli_double(optarg, &to.ring_tol) || to.ring_tol < 0 || to.ring_tol > 10)
                return mm_cli_usage("tunnels", "--ring-tol needs a distance in Å from 0 to 10,"
                                    " not '%s'", optarg);
        } else if ((r = mm_cli_input_option("tunnels", opt, optarg, &in)) <= 0)
            return r < 0 ? MM_CLI_EXIT_USAGE : mm_cli_usage("tunnels", "unknown option");
    }
    if (optind != argc - 1)
        return mm_cli_usage("tunnels", "needs exactly one input FILE");
    const mm_write_format *of;
    if (mm_cli_out_format("tunnels", "-o", outpath, MM_WRITE_BIT(MM_WRITE_JSON)
                          | MM_WRITE_BIT(MM_WRITE_TEXT), as_json ? MM_WRITE_JSON : MM_WRITE_TEXT,
                          &of))
        return MM_CLI_EXIT_USAGE;
    if (as_json && of->kind != MM_WRITE_JSON)
        return mm_cli_usage("tunnels", "--json with -o %s: a JSON report goes to a .json file",
                            outpath);
    as_json = of->kind == MM_WRITE_JSON;
    to.probe = in.policy.probe;
    mm_mol *mol;
    mm_selection *sel;
    mm_spheres *sph;
    mm_err err;
    if ((r = mm_cli_load_pbc("tunnels", argv[optind], &in, &mol, &sel, &sph, NULL)))
        return r;
    int rc = run(argv[optind], mol, sph, &to, outpath, as_json, &err);
    mm_spheres_free(sph);
    mm_selection_free(sel);
    mm_mol_free(mol);
    return rc ? mm_cli_fail("tunnels", &err) : MM_CLI_EXIT_OK;
}
