/* core/match_symm.c — names that a side chain's symmetry makes arbitrary
 * (see mm_match_symmetric_swaps in core/match_impl.h).
 *
 * A phenyl ring flipped by 180° about its axis, the two oxygens of a
 * carboxylate or the two terminal nitrogens of a guanidinium are the same
 * chemistry whichever atom is called 1 and which 2, and structures from
 * different sources (or frames of one trajectory) often disagree.  Pairing
 * by names then makes a morph turn the ring through itself.  RMSD tools
 * (e.g. PyMOL's pair_fit users, MDAnalysis' symmetry-corrected RMSD) swap
 * such names when the swap brings the atoms closer; so does this, after the
 * superposition, once per residue. */
#include <string.h>

#include "core/match_impl.h"

/* Residues whose named atoms come in equivalent pairs; every pair of a
 * residue is swapped together (a ring flips as one). */
typedef struct {
    const char *resname;
    int n;                       /* pairs */
    const char *one[2], *two[2]; /* one[k] is equivalent to two[k] */
} symm_residue;

static const symm_residue SYMM[] = {
    {"PHE", 2, {"CD1", "CE1"}, {"CD2", "CE2"}},
    {"TYR", 2, {"CD1", "CE1"}, {"CD2", "CE2"}},
    {"ASP", 1, {"OD1", NULL}, {"OD2", NULL}},
    {"GLU", 1, {"OE1", NULL}, {"OE2", NULL}},
    {"ARG", 1, {"NH1", NULL}, {"NH2", NULL}},
};

static const mm_atom *atom_at(const mm_match_input *in, size_t i)
{
    return &in->mol->atoms[in->sel->atom[i]];
}

static int same_residue(const mm_atom *x, const mm_atom *y)
{
    return x->resseq == y->resseq && x->icode == y->icode &&
           !strcmp(x->chain, y->chain) && !strcmp(x->resname, y->resname);
}

/* The pair (by index into pairs, near k) whose A atom is named `name` in
 * the residue of pair k's A atom and whose B atom, in the residue of pair
 * k's B atom, is named x or y; -1 if none.  A residue's atoms are
 * contiguous in the policy order, so the search stays within a window. */
static long find_pair(const mm_match_input *a, const mm_match_input *b,
                      const mm_match_pair *pairs, size_t n, size_t k,
                      const char *name, const char *x, const char *y)
{
    const mm_atom *ra = atom_at(a, pairs[k].a), *rb = atom_at(b, pairs[k].b);
    size_t lo = k > 40 ? k - 40 : 0, hi = k + 40 < n ? k + 40 : n;
    for (size_t q = lo; q < hi; q++) {
        const mm_atom *u = atom_at(a, pairs[q].a), *v = atom_at(b, pairs[q].b);
        if (!strcmp(u->name, name) && (!strcmp(v->name, x) || !strcmp(v->name, y)) &&
            same_residue(u, ra) && same_residue(v, rb))
            return (long)q;
    }
    return -1;
}

static double dist2_after(const mm_xform *xf, const double *pa,
                          const double *pb)
{
    double q[3], d = 0;
    mm_xform_apply(xf, pa, q);
    for (int k = 0; k < 3; k++)
        d += (q[k] - pb[k]) * (q[k] - pb[k]);
    return d;
}

/* Residue of pair k (its A atom named s->one[0]): swaps the B partners of
 * every pair of s when that lowers the summed squared distance (so a
 * residue swapped once can be swapped back after a refit).  Returns the
 * number of pairs swapped (0 or 2·s->n). */
static size_t try_swap(const mm_match_input *a, const mm_match_input *b,
                       const mm_xform *xf, mm_match_pair *pairs, size_t n,
                       size_t k, const symm_residue *s)
{
    long p1[2], p2[2];
    double keep = 0, swap = 0;
    for (int g = 0; g < s->n; g++) {
        p1[g] = find_pair(a, b, pairs, n, k, s->one[g], s->one[g], s->two[g]);
        p2[g] = find_pair(a, b, pairs, n, k, s->two[g], s->one[g], s->two[g]);
        if (p1[g] < 0 || p2[g] < 0 || pairs[p1[g]].b == pairs[p2[g]].b)
            return 0;
        const double *a1 = a->sph->xyz + 3 * pairs[p1[g]].a;
        const double *a2 = a->sph->xyz + 3 * pairs[p2[g]].a;
        const double *b1 = b->sph->xyz + 3 * pairs[p1[g]].b;
        const double *b2 = b->sph->xyz + 3 * pairs[p2[g]].b;
        keep += dist2_after(xf, a1, b1) + dist2_after(xf, a2, b2);
        swap += dist2_after(xf, a1, b2) + dist2_after(xf, a2, b1);
    }
    if (!(swap < keep))
        return 0;
    for (int g = 0; g < s->n; g++) {
        size_t t = pairs[p1[g]].b;
        pairs[p1[g]].b = pairs[p2[g]].b;
        pairs[p2[g]].b = t;
    }
    return 2 * (size_t)s->n;
}

size_t mm_match_symmetric_swaps(const mm_match_input *a,
                                const mm_match_input *b, const mm_xform *xf,
                                mm_match_pair *pairs, size_t n)
{
    size_t swapped = 0;
    if (!a->mol || !a->sel || !b->mol || !b->sel)
        return 0;
    for (size_t k = 0; k < n; k++) {
        const mm_atom *x = atom_at(a, pairs[k].a);
        for (size_t s = 0; s < sizeof SYMM / sizeof SYMM[0]; s++)
            if (!strcmp(x->resname, SYMM[s].resname) &&
                !strcmp(x->name, SYMM[s].one[0]))
                swapped += try_swap(a, b, xf, pairs, n, k, &SYMM[s]);
    }
    return swapped;
}
