/* core/select.h — the atom policy: which atoms of a molecule become spheres.
 *
 * By default: the first model, no water, no hydrogens, every chain, and for
 * atoms with alternate locations the one with the highest occupancy (ties go
 * to the first in the file).  An atom selection (core/atomsel.h) keeps only
 * the atoms it selects; one that names water or hydrogen explicitly
 * (mm_atomsel_mentions) lifts the no-water or no-hydrogen default, so that
 * "resname HOH" or "hydrogen and resid 12" select what they say.
 * mm_select returns the kept atom indices in file order plus counts of what
 * was dropped and why; the caller owns the result.
 */
#ifndef MM_CORE_SELECT_H
#define MM_CORE_SELECT_H

#include <stddef.h>

#include "core/api.h"
#include "core/atomsel.h"
#include "core/mol.h"
#include "core/spheres.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_policy {
    int model;            /* 1-based position among the file's models */
    int keep_water;
    int keep_hydrogens;
    const char *chains;   /* chain ids to keep, NULL for all; borrowed.  "A,BC" names
                             whole ids; a word without commas ("AB") is one id when the
                             model has a chain of that id, else one-character ids (A, B) */
    double probe;         /* added to every radius (Å) */
    int allow_empty;      /* 1: keeping no atom is a result (info), not an error */
    const mm_atomsel *select; /* keep only these atoms, NULL for all; borrowed */
    const mm_atomsel *input_select; /* the input's own selection (mm_frame.select), which
                                     * must hold as well; NULL for none; borrowed */
} mm_policy;

/* Fills *p with the default policy (model 1, no water, no hydrogens, every
 * chain, probe 0, no selection). */
MM_API void mm_policy_default(mm_policy *p);

typedef struct mm_selection {
    size_t n;
    size_t *atom;              /* n indices into mol->atoms, file order */
    size_t model_atoms;        /* records in the chosen model */
    size_t dropped_water;
    size_t dropped_hydrogens;
    size_t dropped_altloc;
    size_t dropped_chain;
    size_t dropped_select;     /* not selected by policy->select or ->input_select */
} mm_selection;

/* Fails with MM_EINVAL when the model does not exist and MM_EEMPTY when no
 * atom is left (unless p->allow_empty), both with a message naming the
 * source. */
MM_API int mm_select(const mm_mol *m, const mm_policy *p, mm_selection **out, mm_err *err);

/* Releases s and its index array; accepts NULL. */
MM_API void mm_selection_free(mm_selection *s);

/* Spheres for the selected atoms: Bondi radius by element (or the radius
 * the file gave) plus probe.  Elements without a Bondi radius get 1.80 Å;
 * their symbols are listed, space-separated and each once, in missing
 * (which may be NULL; missing_size bytes). */
MM_API int mm_select_spheres(const mm_mol *m, const mm_selection *sel, double probe,
                      mm_spheres **out, char *missing, size_t missing_size, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
