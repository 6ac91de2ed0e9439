/* libFuzzer target for the atom-selection parser (core/atomsel.h): every
 * input is an expression; one that compiles is evaluated on a small
 * molecule (insertion codes, water, hydrogens, a ligand, a nucleotide), and
 * "not (X)" must select exactly the atoms X does not. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/atomsel.h"
#include "core/mol.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef struct fuzz_atom {
    const char *name, *resname, *chain, *element;
    int resseq;
    char icode;
    int hetatm;
} fuzz_atom;

static const fuzz_atom atoms[] = {
    {"N", "ALA", "A", "N", 1, ' ', 0},   {"CA", "ALA", "A", "C", 1, ' ', 0},
    {"CB", "ALA", "A", "C", 1, ' ', 0},  {"H", "ALA", "A", "H", 1, ' ', 0},
    {"CA", "GLY", "A", "C", 56, 'A', 0}, {"O", "GLY", "B", "O", 57, ' ', 0},
    {"P", "DA", "C", "P", 3, ' ', 0},    {"C4'", "DA", "C", "C", 3, ' ', 0},
    {"FE", "HEM", "A", "Fe", 200, ' ', 1}, {"O", "HOH", "", "O", 301, ' ', 1},
};

static mm_mol *molecule(void)
{
    mm_mol *m;
    mm_err err;
    if (mm_mol_create("fuzz", "pdb", &m, &err))
        return NULL;
    for (size_t i = 0; i < sizeof atoms / sizeof atoms[0]; i++) {
        mm_atom a;
        memset(&a, 0, sizeof a);
        snprintf(a.name, sizeof a.name, "%s", atoms[i].name);
        snprintf(a.resname, sizeof a.resname, "%s", atoms[i].resname);
        snprintf(a.chain, sizeof a.chain, "%s", atoms[i].chain);
        snprintf(a.element, sizeof a.element, "%s", atoms[i].element);
        a.resseq = atoms[i].resseq;
        a.icode = atoms[i].icode;
        a.altloc = ' ';
        a.hetatm = (unsigned char)atoms[i].hetatm;
        a.serial = (int)i + 1;
        a.xyz[0] = 1.5 * (double)i;
        a.occupancy = 1;
        if (mm_mol_add_atom(m, &a, &err)) {
            mm_mol_free(m);
            return NULL;
        }
    }
    return m;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 16), *neg = malloc(size + 16);
    mm_atomsel *s = NULL, *n = NULL;
    mm_mol *m = molecule();
    mm_err err;
    unsigned char a[16], b[16];
    if (!text || !neg || !m)
        goto done;
    memcpy(text, data, size);
    text[size] = '\0';
    snprintf(neg, size + 16, "not (%s)", text);
    if (mm_atomsel_compile(text, &s, &err) != MM_OK)
        goto done;
    if (mm_atomsel_eval(s, m, 0, m->natoms, a, &err) != MM_OK)
        goto done;
    /* A NUL inside the input ends the expression; "not (...)" then holds
     * the same text, and the complement must follow, unless a ')' in it
     * closed the parenthesis early (then the negation may not compile). */
    if (mm_atomsel_compile(neg, &n, &err) == MM_OK && !strchr(text, ')')
        && mm_atomsel_eval(n, m, 0, m->natoms, b, &err) == MM_OK)
        for (size_t i = 0; i < m->natoms; i++)
            if (a[i] == b[i])
                abort();
done:
    mm_atomsel_free(n);
    mm_atomsel_free(s);
    mm_mol_free(m);
    free(neg);
    free(text);
    return 0;
}
