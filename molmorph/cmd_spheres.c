/* molmorph spheres: the spheres the atom policy yields, one "x y z r" line
 * each (the MSMS xyzr convention), in the policy's atom order. */
#include <stdio.h>
#include <string.h>

#include "formats/xyz.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"

void mm_cli_help_spheres(FILE *out)
{
    fprintf(out,
            "usage: molmorph spheres FILE [OPTIONS] [-o OUT.xyzr]\n\n"
            "Writes one line 'x y z r' per sphere that the atom policy keeps (Bondi radii\n"
            "plus --probe), in file order; sphere i is atom i of the policy's order, the\n"
            "index every report uses.  FILE may be '-' (PDB on stdin).  The numbers have\n"
            "all 17 digits, so reading the file back gives the very spheres analysed.\n\n"
            "options:\n"
            "  -o, --output OUT   write to OUT.xyzr instead of stdout ('-' = stdout)\n" MM_CLI_INPUT_HELP
            "\nexample:\n  molmorph spheres protein.pdb --probe 1.4 -o protein.xyzr\n");
}

int mm_cli_cmd_spheres(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'}, MM_CLI_INPUT_LONGOPTS, {NULL, 0, NULL, 0}};
    mm_cli_input_opts in;
    const char *outpath = NULL;
    int opt, r;
    mm_cli_input_opts_default(&in);
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (opt == 'h')
            return mm_cli_help_spheres(stdout), MM_CLI_EXIT_OK;
        if (opt == 'o')
            outpath = optarg;
        else if ((r = mm_cli_input_option("spheres", opt, optarg, &in)) <= 0)
            return r < 0 ? MM_CLI_EXIT_USAGE : mm_cli_usage("spheres", "unknown option");
    }
    if (optind != argc - 1)
        return mm_cli_usage("spheres", "needs exactly one input FILE");
    const mm_write_format *of;
    if (mm_cli_out_format("spheres", "-o", outpath, MM_WRITE_BIT(MM_WRITE_XYZR), MM_WRITE_XYZR, &of))
        return MM_CLI_EXIT_USAGE;
    mm_mol *mol;
    mm_spheres *sph;
    if ((r = mm_cli_load("spheres", argv[optind], &in, &mol, NULL, &sph)))
        return r;
    mm_cli_out out;
    mm_err err;
    int rc = mm_cli_out_open(outpath, &out, &err);
    if (!rc)
        rc = mm_cli_out_done(&out, mm_xyzr_write(out.f, sph, &err), &err);
    mm_spheres_free(sph);
    mm_mol_free(mol);
    return rc ? mm_cli_fail("spheres", &err) : MM_CLI_EXIT_OK;
}
