/* molmorph build-demo DIR: writes the demo molecules, all built from
 * idealized geometry by core/build (nothing copied from elsewhere). */
#include <stdio.h>
#include <string.h>

#include "core/build.h"
#include "formats/pdb.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"

void mm_cli_help_build_demo(FILE *out)
{
    fprintf(out,
            "usage: molmorph build-demo DIR\n\n"
            "Writes the demo molecules into DIR (which must exist):\n"
            "  ala12_helix.pdb    12-residue poly-alanine, alpha-helix (phi -57, psi -47)\n"
            "  ala12_strand.pdb   the same peptide as a beta strand (phi -139, psi 135)\n"
            "  c60.pdb            buckminsterfullerene, C-C 1.44 Å (one enclosed void)\n"
            "  cnt66.pdb          open (6,6) carbon nanotube, 15 Å long (one tunnel)\n");
}

static int write_one(const char *dir, const char *name, mm_mol *m, mm_err *err)
{
    char path[4096];
    mm_cli_out out;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    int rc = mm_cli_out_open(path, &out, err);
    if (rc)
        return rc;
    fprintf(out.f, "%-80s\n", "REMARK   built by molmorph build-demo from idealized geometry");
    rc = mm_pdb_write(out.f, m->atoms, m->natoms, NULL, 1, 0, err);
    return mm_cli_out_done(&out, rc, err);
}

int mm_cli_cmd_build_demo(int argc, char **argv)
{
    mm_err err;
    mm_mol *m[4] = {NULL, NULL, NULL, NULL};
    static const char *const names[4] = {"ala12_helix.pdb", "ala12_strand.pdb", "c60.pdb",
                                          "cnt66.pdb"};
    static const struct option longopts[] = {{"help", no_argument, NULL, 'h'}, {NULL, 0, NULL, 0}};
    int opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "h", longopts, NULL)) != -1) {
        if (opt == 'h')
            return mm_cli_help_build_demo(stdout), MM_CLI_EXIT_OK;
        return mm_cli_usage("build-demo", "unknown option");
    }
    if (optind != argc - 1)
        return mm_cli_usage("build-demo", "needs exactly one output folder");
    const char *dir = argv[optind];
    int rc = mm_build_polyala(12, -57, -47, &m[0], &err);
    if (!rc)
        rc = mm_build_polyala(12, -139, 135, &m[1], &err);
    if (!rc)
        rc = mm_build_c60(1.44, &m[2], &err);
    if (!rc)
        rc = mm_build_nanotube(6, 6, 15.0, &m[3], &err);
    for (int i = 0; i < 4 && !rc; i++)
        rc = write_one(dir, names[i], m[i], &err);
    for (int i = 0; i < 4; i++)
        mm_mol_free(m[i]);
    return rc ? mm_cli_fail("build-demo", &err) : MM_CLI_EXIT_OK;
}
