/* mmconvert — test driver: reads a structure with the library's readers and
 * either dumps every atom of every model as tab-separated fields (default)
 * or writes it back as PDB, XYZ or mmCIF (all models), so that the Python
 * tests can compare our reading and writing with gemmi's.  -f FORMAT is
 * mm_read's format argument (e.g. "cif+label").
 *   mmconvert [-f FORMAT] IN [dump|pdb|xyz|cif] [OUT]
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "formats/cif.h"
#include "formats/pdb.h"
#include "formats/read.h"
#include "formats/xyz.h"

static void dump(const mm_mol *m, FILE *f)
{
    for (size_t k = 0; k < m->nmodels; k++)
        for (size_t i = 0; i < m->models[k].count; i++) {
            const mm_atom *a = &m->atoms[m->models[k].first + i];
            fprintf(f, "%zu\t%d\t%s\t%c\t%s\t%s\t%d\t%c\t%.3f\t%.3f\t%.3f\t%.2f\t%.2f\t%s\t%d\n",
                    k + 1, a->serial, a->name, a->altloc, a->resname, a->chain, a->resseq,
                    a->icode, a->xyz[0], a->xyz[1], a->xyz[2], a->occupancy, a->bfactor,
                    a->element, a->hetatm);
        }
}

/* Models of equal size are written as frames; otherwise model 1 only. */
static int write_all(const mm_mol *m, const char *fmt, FILE *f, mm_err *err)
{
    size_t n = m->models[0].count, frames = m->nmodels;
    for (size_t k = 1; k < m->nmodels; k++)
        if (m->models[k].count != n)
            frames = 1;
    double *xyz = malloc(3 * n * frames * sizeof *xyz);
    if (!xyz)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; k < frames; k++)
        for (size_t i = 0; i < n; i++)
            memcpy(&xyz[3 * (k * n + i)], m->atoms[m->models[k].first + i].xyz, 3 * sizeof(double));
    int rc = strcmp(fmt, "pdb") == 0 ? mm_pdb_write(f, m->atoms, n, xyz, frames, 0, err)
           : strcmp(fmt, "cif") == 0 ? mm_cif_write(f, "mmconvert", m->atoms, n, xyz, NULL, frames, err)
                                     : mm_xyz_write(f, m->atoms, n, xyz, frames, NULL, err);
    free(xyz);
    return rc;
}

int main(int argc, char **argv)
{
    mm_err err;
    mm_mol *m;
    const char *format = NULL;
    if (argc > 2 && strcmp(argv[1], "-f") == 0) {
        format = argv[2];
        argv += 2;
        argc -= 2;
    }
    if (argc < 2) {
        fprintf(stderr, "usage: mmconvert [-f FORMAT] IN [dump|pdb|xyz|cif] [OUT]\n");
        return 1;
    }
    const char *mode = argc > 2 ? argv[2] : "dump";
    if (mm_read(argv[1], format, &m, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 2;
    }
    FILE *f = argc > 3 ? fopen(argv[3], "w") : stdout;
    int rc = 0;
    if (!f)
        rc = 3;
    else if (strcmp(mode, "dump") == 0)
        dump(m, f);
    else if (write_all(m, mode, f, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        rc = 2;
    }
    if (f && f != stdout)
        fclose(f);
    mm_mol_free(m);
    return rc;
}
