/* core/atomsel.h — a small atom-selection language, as PyMOL and
 * MDAnalysis users write them.
 *
 *   expr    := or
 *   or      := and { "or" and }
 *   and     := unary { "and" unary }
 *   unary   := "not" unary | "within" D "of" unary | primary
 *   primary := "(" expr ")" | "all" | "none" | FLAG | FIELD VALUE { VALUE }
 *   FLAG    := protein | nucleic | ligand | hetatm | backbone | sidechain
 *            | water | hydrogen
 *   FIELD   := chain | resid | resname | name | element | segid | index | serial
 *
 * "not" binds tighter than "and", which binds tighter than "or".  Keywords
 * are case-insensitive; values are case-sensitive except elements.  String
 * values may hold the wildcards * and ?.  resid values are N, NA (with an
 * insertion code), or ranges N-M / N:M (each end may carry an insertion
 * code; ranges order residues by number, then insertion code, none first).
 * index values are 0-based positions in the model, serial values the
 * file's atom serials; both take N, N-M or N:M.  "within D of X" keeps the
 * atoms no farther than D Å from an atom of X (X included).
 *
 * A compiled selection is immutable: evaluate it on any number of
 * molecules, from any number of threads.  The caller owns what
 * mm_atomsel_compile returns and frees it with mm_atomsel_free.
 */
#ifndef MM_CORE_ATOMSEL_H
#define MM_CORE_ATOMSEL_H

#include <stddef.h>

#include "core/api.h"
#include "core/err.h"
#include "core/mol.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_atomsel mm_atomsel;

/* Compiles text.  On a syntax error fails with MM_EPARSE and a message such
 * as "unexpected 'x' at column 12" (1-based columns of text). */
MM_API int mm_atomsel_compile(const char *text, mm_atomsel **out, mm_err *err);

/* Releases s; accepts NULL. */
MM_API void mm_atomsel_free(mm_atomsel *s);

/* The text s was compiled from (owned by s). */
MM_API const char *mm_atomsel_text(const mm_atomsel *s);

/* What a selection names explicitly, for the atom policy's defaults. */
enum { MM_ATOMSEL_WATER = 1, MM_ATOMSEL_HYDROGEN = 2 };

/* 1 when s names what (MM_ATOMSEL_WATER: the keyword water or a resname
 * that is a water name; MM_ATOMSEL_HYDROGEN: the keyword hydrogen or
 * element H or D), else 0. */
MM_API int mm_atomsel_mentions(const mm_atomsel *s, int what);

/* Evaluates s on the atoms m->atoms[first .. first+count-1] (one model):
 * mask[i] becomes 1 when atom first+i is selected, else 0 (mask holds
 * count bytes, caller-owned).  Fails only with MM_ENOMEM or MM_EINVAL
 * (coordinates a "within" cannot use). */
MM_API int mm_atomsel_eval(const mm_atomsel *s, const mm_mol *m, size_t first, size_t count,
                           unsigned char *mask, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
