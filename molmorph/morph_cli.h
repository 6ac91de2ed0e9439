/* molmorph/morph_cli.h — the pieces of `molmorph morph`: user pairs, the
 * particles of the morph (one per matched pair, with A's atom records,
 * residue groups and bonds), and the JSON report. */
#ifndef MM_MORPH_CLI_H
#define MM_MORPH_CLI_H

#include <jansson.h>

#include "core/bonds.h"
#include "core/geomorph.h"
#include "core/match.h"
#include "core/morph.h"
#include "core/mol.h"
#include "core/select.h"

/* A loaded input: molecule, policy selection and spheres (owned). */
typedef struct mm_side {
    mm_mol *mol;
    mm_selection *sel;
    mm_spheres *sph;
} mm_side;

void mm_side_free(mm_side *s);

/* Parses 'A:chain/resseq/name=B:chain/resseq/name' into sphere indices of
 * the two sides; returns 0 or -1 with a message in err. */
int mm_morph_parse_pair(const char *text, const mm_side *a, const mm_side *b, size_t out[2],
                        mm_err *err);

/* 1 when text has the form 'A:chain/resseq/name=B:chain/resseq/name' (the
 * atoms it names are looked up later, by mm_morph_parse_pair). */
int mm_morph_pair_wellformed(const char *text);

/* Reads pairs, one per line ('#' comments), appending to *pairs. */
int mm_morph_read_pairs(const char *path, const mm_side *a, const mm_side *b,
                        size_t (**pairs)[2], size_t *n, mm_err *err);

/* The particles: positions, radii, A's atom records, residue groups and the
 * bonds among them, for the atom pairs of the match or (lod) the spheres of
 * one hierarchy step. */
typedef struct mm_particles {
    size_t n;
    double *a, *b, *ra, *rb;
    size_t *group;
    mm_atom *atoms;
    mm_bond *bonds;
    size_t nbonds;
} mm_particles;

int mm_particles_from_atoms(const mm_side *a, const mm_side *b, const mm_match_result *r,
                            mm_particles *p, mm_err *err);
int mm_particles_from_level(const mm_match_result *r, const mm_match_level *lv, mm_particles *p,
                            mm_err *err);
void mm_particles_free(mm_particles *p);

/* Seconds per stage of the command beyond the match's own: hierarchies
 * built for --progressive (added to the match's), frames, writing, total. */
typedef struct mm_morph_times {
    double hierarchy, frames, writing, total;
} mm_morph_times;

/* The report; g (NULL unless --progressive) adds "progressive". */
json_t *mm_morph_report(const char *a, const char *b, const mm_match_result *r,
                        const mm_morph_result *m, const mm_particles *p,
                        const mm_geomorph_result *g, const mm_morph_times *t);

#endif
