/* Unpaired residues named, and A's ligands carried along the morph
 * (core/particles.h, mm_particles_carry). */
#include "core/particles.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

/* One side's pairing state: which selected atoms are paired. */
typedef struct side {
    const mm_match_input *in;
    unsigned char *paired;
} side;

static const mm_atom *atom_of(const side *s, size_t i)
{
    return &s->in->mol->atoms[s->in->sel->atom[i]];
}

static int same_residue(const mm_atom *p, const mm_atom *q)
{
    return p->resseq == q->resseq && p->icode == q->icode && !strcmp(p->chain, q->chain)
           && !strcmp(p->resname, q->resname);
}

/* The end (one past) of the residue that starts at i. */
static size_t residue_end(const side *s, size_t i)
{
    size_t e = i + 1;
    while (e < s->in->sel->n && same_residue(atom_of(s, i), atom_of(s, e)))
        e++;
    return e;
}

static int is_ligand(const mm_atom *a)
{
    return a->hetatm && strcmp(a->resname, "HOH") && strcmp(a->resname, "WAT")
           && strcmp(a->resname, "DOD");
}

/* Appends the residues of s with unpaired atoms to *list. */
static int list_unpaired(const side *s, mm_particles_residue **list, size_t *n)
{
    for (size_t i = 0, e; i < s->in->sel->n; i = e) {
        size_t free_atoms = 0;
        e = residue_end(s, i);
        for (size_t k = i; k < e; k++)
            free_atoms += !s->paired[k];
        if (!free_atoms)
            continue;
        mm_particles_residue *nl = mm_realloc_array(*list, *n + 1, sizeof *nl);
        if (!nl)
            return -1;
        *list = nl;
        const mm_atom *a = atom_of(s, i);
        mm_particles_residue *r = &nl[(*n)++];
        memset(r, 0, sizeof *r);
        snprintf(r->chain, sizeof r->chain, "%s", a->chain);
        snprintf(r->resname, sizeof r->resname, "%s", a->resname);
        r->resseq = a->resseq;
        r->icode = a->icode;
        r->atoms = free_atoms;
    }
    return 0;
}

/* The first residue of B, unpaired as a whole, named as A's residue at i
 * (the same chain and number preferred); (size_t)-1 when none. */
static size_t partner_residue(const side *sa, size_t i, const side *sb, const unsigned char *used)
{
    const mm_atom *a = atom_of(sa, i);
    size_t any = (size_t)-1;
    for (size_t j = 0, e; j < sb->in->sel->n; j = e) {
        e = residue_end(sb, j);
        const mm_atom *b = atom_of(sb, j);
        int free_all = 1;
        for (size_t k = j; k < e; k++)
            free_all &= !sb->paired[k] && !used[k];
        if (!free_all || strcmp(a->resname, b->resname))
            continue;
        if (b->resseq == a->resseq && !strcmp(b->chain, a->chain))
            return j;
        if (any == (size_t)-1)
            any = j;
    }
    return any;
}

/* The rigid motion of the pairs within MM_CARRY_CONTACT of A's atoms
 * i .. e-1 (A onto B), else r's. */
static void binding_motion(const side *sa, size_t i, size_t e, const mm_particles *p,
                           const mm_match_result *r, mm_xform *xf)
{
    size_t m = 0;
    double *pa = mm_alloc_array(p->n_pairs ? p->n_pairs : 1, 3 * sizeof *pa);
    double *pb = mm_alloc_array(p->n_pairs ? p->n_pairs : 1, 3 * sizeof *pb);
    *xf = r->xf;
    for (size_t k = 0; pa && pb && k < p->n_pairs; k++)
        for (size_t l = i; l < e; l++) {
            const double *x = sa->in->sph->xyz + 3 * l, *y = p->a + 3 * k;
            double d2 = (x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1])
                        + (x[2] - y[2]) * (x[2] - y[2]);
            if (d2 < MM_CARRY_CONTACT * MM_CARRY_CONTACT) {
                memcpy(pa + 3 * m, p->a + 3 * k, 3 * sizeof *pa);
                memcpy(pb + 3 * m++, p->b + 3 * k, 3 * sizeof *pb);
                break;
            }
        }
    mm_align_result fit;
    if (m >= 3 && mm_align_fit(m, pa, pb, NULL, 0, &fit, NULL) == MM_OK)
        *xf = fit.xf;
    free(pa);
    free(pb);
}

static int grow(mm_particles *p, size_t n)
{
    double *a = mm_realloc_array(p->a, n, 3 * sizeof *a);
    if (a)
        p->a = a;
    double *b = mm_realloc_array(p->b, n, 3 * sizeof *b);
    if (b)
        p->b = b;
    double *ra = mm_realloc_array(p->ra, n, sizeof *ra);
    if (ra)
        p->ra = ra;
    double *rb = mm_realloc_array(p->rb, n, sizeof *rb);
    if (rb)
        p->rb = rb;
    size_t *g = mm_realloc_array(p->group, n, sizeof *g);
    if (g)
        p->group = g;
    mm_atom *at = mm_realloc_array(p->atoms, n, sizeof *at);
    if (at)
        p->atoms = at;
    return a && b && ra && rb && g && at ? 0 : -1;
}

/* The unused atom of B's residue j0 named as A's atom at l; (size_t)-1 when none. */
static size_t partner_atom(const side *sa, size_t l, const side *sb, size_t j0,
                           const unsigned char *used)
{
    if (j0 == (size_t)-1)
        return j0;
    for (size_t k = j0, e = residue_end(sb, j0); k < e; k++)
        if (!used[k] && !strcmp(atom_of(sb, k)->name, atom_of(sa, l)->name))
            return k;
    return (size_t)-1;
}

/* A's unpaired atoms i .. e-1 as particles of one rigid group: at their
 * same-named B atom in residue j0, else moved by xf.  Returns how many
 * atoms B paired by name, or -1 when out of memory. */
static long add_residue(const side *sa, const side *sb, size_t i, size_t e, size_t j0,
                        const mm_xform *xf, unsigned char *used, size_t *amap, mm_particles *p)
{
    long named = 0;
    for (size_t l = i; l < e; l++) {
        if (sa->paired[l])
            continue;
        size_t k = p->n, j = partner_atom(sa, l, sb, j0, used);
        if (grow(p, k + 1))
            return -1;
        memcpy(p->a + 3 * k, sa->in->sph->xyz + 3 * l, 3 * sizeof *p->a);
        p->ra[k] = sa->in->sph->r[l];
        if (j != (size_t)-1) {
            memcpy(p->b + 3 * k, sb->in->sph->xyz + 3 * j, 3 * sizeof *p->b);
            p->rb[k] = sb->in->sph->r[j];
            used[j] = 1;
            named++;
        } else {
            mm_xform_apply(xf, p->a + 3 * k, p->b + 3 * k);
            p->rb[k] = p->ra[k];
        }
        p->group[k] = i;
        p->atoms[k] = *atom_of(sa, l);
        p->atoms[k].serial = (int)k + 1;
        amap[l] = k;
        p->n++;
    }
    return named;
}

static void mark(mm_particles_residue *list, size_t n, const mm_atom *a, int how)
{
    for (size_t k = 0; k < n; k++)
        if (list[k].resseq == a->resseq && list[k].icode == a->icode
            && !strcmp(list[k].chain, a->chain) && !strcmp(list[k].resname, a->resname))
            list[k].carried = how;
}

/* A's bonds among the carried atoms (amap: A selection index -> particle). */
static int carried_bonds(const mm_match_input *a, const size_t *amap, mm_particles *p,
                         mm_err *err)
{
    mm_bond *ba = NULL;
    size_t nba = 0;
    int rc = mm_bonds_infer(a->mol, a->sel->atom, a->sel->n, a->sph->xyz, &ba, &nba, err);
    for (size_t k = 0; !rc && k < nba; k++) {
        size_t i = amap[ba[k].i], j = amap[ba[k].j];
        if (i == (size_t)-1 || j == (size_t)-1)
            continue;
        mm_bond *nb = mm_realloc_array(p->bonds, p->nbonds + 1, sizeof *nb);
        if (!nb) {
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
            break;
        }
        p->bonds = nb;
        nb[p->nbonds].i = i < j ? i : j;
        nb[p->nbonds].j = i < j ? j : i;
        nb[p->nbonds++].kind = ba[k].kind;
    }
    free(ba);
    return rc;
}

/* Carries every unpaired hetero residue of A (see mm_particles_carry). */
static int carry_ligands(const side *sa, const side *sb, const mm_match_result *r,
                         mm_particles *p, mm_err *err)
{
    size_t na = sa->in->sel->n;
    unsigned char *used = mm_calloc_array(sb->in->sel->n + 1, 1);
    size_t *amap = mm_alloc_array(na + 1, sizeof *amap);
    int rc = used && amap ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; !rc && k < na; k++)
        amap[k] = (size_t)-1;
    for (size_t i = 0, e; !rc && i < na; i = e) {
        e = residue_end(sa, i);
        int any = 0;
        for (size_t l = i; l < e; l++)
            any |= !sa->paired[l];
        if (!any || !is_ligand(atom_of(sa, i)))
            continue;
        size_t j0 = partner_residue(sa, i, sb, used);
        mm_xform xf;
        binding_motion(sa, i, e, p, r, &xf);
        long named = add_residue(sa, sb, i, e, j0, &xf, used, amap, p);
        if (named < 0) {
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
            break;
        }
        mark(p->unmatched_a, p->n_unmatched_a, atom_of(sa, i), named ? MM_CARRY_BY_NAME
                                                                    : MM_CARRY_RIGID);
        if (named)
            mark(p->unmatched_b, p->n_unmatched_b, atom_of(sb, j0), MM_CARRY_BY_NAME);
    }
    if (!rc)
        rc = carried_bonds(sa->in, amap, p, err);
    free(used);
    free(amap);
    return rc;
}

int mm_particles_carry(const mm_match_input *a, const mm_match_input *b,
                       const mm_match_result *r, int carry, mm_particles *p, mm_err *err)
{
    side sa = {a, mm_calloc_array(a->sel->n + 1, 1)}, sb = {b, mm_calloc_array(b->sel->n + 1, 1)};
    int rc = sa.paired && sb.paired ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; !rc && k < r->n; k++) {
        sa.paired[r->pairs[k].a] = 1;
        sb.paired[r->pairs[k].b] = 1;
    }
    if (!rc && (list_unpaired(&sa, &p->unmatched_a, &p->n_unmatched_a)
                || list_unpaired(&sb, &p->unmatched_b, &p->n_unmatched_b)))
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    if (!rc && carry)
        rc = carry_ligands(&sa, &sb, r, p, err);
    free(sa.paired);
    free(sb.paired);
    return rc;
}
