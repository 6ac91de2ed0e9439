/* formats/gro.h — GROMACS .gro coordinate files.
 *
 * One or more frames (each a title line, an atom count, fixed-column atom
 * lines and a box line); every frame becomes a model.  Coordinates are
 * converted from nm to Å.  The coordinate field width is taken from the
 * first atom line's decimal points (GROMACS writes wider fields at higher
 * precision), as GROMACS and MDAnalysis read it; velocities, when present,
 * are checked but not kept.  Residue numbers that wrap past 99999 to 0 are
 * unwrapped (100000 added at each wrap, as MDAnalysis does); atom serials
 * are the atom's position in its frame (the file's wrap too).  Elements are
 * inferred from atom and residue names.  The box line (3 numbers for a
 * rectangular box, 9 for a triclinic one, nm) becomes the cell a, b, c (Å),
 * alpha, beta, gamma (degrees); an all-zero box means none.  The title's
 * "t= TIME" (ps) and "step= N" are kept per frame.
 */
#ifndef MM_FORMATS_GRO_H
#define MM_FORMATS_GRO_H

#include "core/api.h"
#include "core/mol.h"
#include "formats/lines.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What a .gro frame says about itself besides its atoms. */
typedef struct mm_gro_frame {
    double cell[6];      /* a, b, c (Å), alpha, beta, gamma (degrees) */
    int has_cell;
    double time_ps;      /* from "t=" in the title */
    int has_time;
    long step;           /* from "step=" in the title, -1 when absent */
} mm_gro_frame;

/* Reads every frame from an opened line reader (the caller keeps and
 * closes it).  *out is the caller's (mm_mol_free); when frames is not NULL,
 * *frames receives one mm_gro_frame per model (the caller frees it with
 * free()).  Both are set only on success; the molecule's cell is the first
 * frame's box and its title the first frame's title.  Errors: MM_EPARSE
 * (file:line: what), MM_EEMPTY, MM_EIO, MM_ENOMEM. */
MM_API int mm_gro_read_lines(mm_lines *r, mm_mol **out, mm_gro_frame **frames, mm_err *err);

/* 1 when the first lines of data (a title, a whole atom count, then an
 * atom line with the GRO columns) look like a .gro file. */
MM_API int mm_gro_sniff(const char *data, size_t len);

#ifdef __cplusplus
}
#endif

#endif
