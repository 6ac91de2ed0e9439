/* formats/traj.h — what a GROMACS trajectory frame carries besides its
 * coordinates (formats/xtc.h, formats/trr.h), and the conversions between
 * a box given as three vectors and a unit cell given as lengths and angles.
 * Plain values; nothing is owned.
 */
#ifndef MM_FORMATS_TRAJ_H
#define MM_FORMATS_TRAJ_H

#include "core/api.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_traj_meta {
    long step;        /* the simulation step */
    double time_ps;   /* the simulation time, ps */
    double box[9];    /* box vectors a, b, c as rows, Å (zeros when unknown) */
    double cell[6];   /* a, b, c (Å), alpha, beta, gamma (degrees), like mm_mol.cell */
    int has_cell;     /* 0 when the file's box is all zero */
} mm_traj_meta;

/* box (three row vectors) -> cell (a, b, c, alpha, beta, gamma); returns 1
 * when the box is usable (three non-zero vectors), else 0 and zeros. */
MM_API int mm_traj_cell_from_box(const double box[9], double cell[6]);

/* cell -> box in the usual orientation (a along x, b in the xy plane);
 * returns 1 when the cell is usable, else 0 and zeros. */
MM_API int mm_traj_box_from_cell(const double cell[6], double box[9]);

#ifdef __cplusplus
}
#endif

#endif
