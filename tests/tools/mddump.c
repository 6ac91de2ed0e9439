/* mddump — test driver: reads a structure or topology with the library's
 * readers (mm_read_topology, so a PSF too; a .gro with its frame facts)
 * and dumps it as tab-separated rows, for tests/test_gro_psf.py:
 *   atom MODEL SERIAL NAME RESNAME RESSEQ ICODE SEGID CHAIN ELEMENT X Y Z
 *   bond SERIAL SERIAL
 *   frame K HAS_CELL A B C ALPHA BETA GAMMA HAS_TIME TIME STEP   (.gro)
 *   mddump IN
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "formats/gro.h"
#include "formats/lines.h"
#include "formats/read.h"

static void dump(const mm_mol *m)
{
    for (size_t k = 0; k < m->nmodels; k++)
        for (size_t i = 0; i < m->models[k].count; i++) {
            const mm_atom *a = &m->atoms[m->models[k].first + i];
            printf("atom\t%zu\t%d\t%s\t%s\t%d\t%c\t%s\t%s\t%s\t%.4f\t%.4f\t%.4f\n", k + 1,
                   a->serial, a->name, a->resname, a->resseq, a->icode, a->segid, a->chain,
                   a->element, a->xyz[0], a->xyz[1], a->xyz[2]);
        }
    for (size_t i = 0; i < m->nconect; i++)
        printf("bond\t%d\t%d\n", m->conect[i][0], m->conect[i][1]);
}

static int dump_gro(const char *path, mm_err *err)
{
    mm_lines *r;
    mm_mol *m;
    mm_gro_frame *f;
    int rc = mm_lines_open(path, &r, err);
    if (rc)
        return rc;
    rc = mm_gro_read_lines(r, &m, &f, err);
    mm_lines_close(r);
    if (rc)
        return rc;
    dump(m);
    for (size_t k = 0; k < m->nmodels; k++)
        printf("frame\t%zu\t%d\t%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t%d\t%.5f\t%ld\n", k + 1,
               f[k].has_cell, f[k].cell[0], f[k].cell[1], f[k].cell[2], f[k].cell[3],
               f[k].cell[4], f[k].cell[5], f[k].has_time, f[k].time_ps, f[k].step);
    free(f);
    mm_mol_free(m);
    return MM_OK;
}

int main(int argc, char **argv)
{
    mm_err err;
    mm_mol *m;
    const char *fmt;
    if (argc != 2) {
        fprintf(stderr, "usage: mddump IN\n");
        return 1;
    }
    int rc = mm_read_detect(argv[1], NULL, &fmt, &err);
    if (!rc && !strcmp(fmt, "gro"))
        rc = dump_gro(argv[1], &err);
    else if (!rc && (rc = mm_read_topology(argv[1], NULL, &m, &err)) == MM_OK) {
        dump(m);
        mm_mol_free(m);
    }
    if (rc) {
        fprintf(stderr, "%s\n", err.msg);
        return 2;
    }
    return 0;
}
