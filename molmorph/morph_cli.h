/* molmorph/morph_cli.h — a loaded input of `molmorph morph`.  The morph's
 * preparation (particles, pivot, progressive set-up) is core/particles.h,
 * user pairs are core/match.h and formats/pairs.h, the report
 * formats/report.h. */
#ifndef MM_MORPH_CLI_H
#define MM_MORPH_CLI_H

#include "core/match.h"
#include "core/mol.h"
#include "core/pbc.h"
#include "core/select.h"
#include "core/spheres.h"

/* A loaded input: molecule, policy selection and spheres (owned). */
typedef struct mm_cli_side {
    mm_mol *mol;
    mm_selection *sel;
    mm_spheres *sph;
    mm_pbc_stats pbc;    /* what unwrapping across the periodic box did */
} mm_cli_side;

void mm_cli_side_free(mm_cli_side *s);

/* The side as the matcher's input (borrowing s's parts; no hierarchy). */
mm_match_input mm_cli_side_input(const mm_cli_side *s);

#endif
