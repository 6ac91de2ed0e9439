#include "core/particles.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/alloc.h"
#include "core/clock.h"

void mm_particles_free(mm_particles *p)
{
    free(p->a);
    free(p->b);
    free(p->ra);
    free(p->rb);
    free(p->group);
    free(p->atoms);
    free(p->bonds);
    memset(p, 0, sizeof *p);
}

static int particles_alloc(mm_particles *p, size_t n)
{
    size_t m = n ? n : 1;
    memset(p, 0, sizeof *p);
    p->n = n;
    p->a = mm_alloc_array(m, 3 * sizeof *p->a);
    p->b = mm_alloc_array(m, 3 * sizeof *p->b);
    p->ra = mm_alloc_array(m, sizeof *p->ra);
    p->rb = mm_alloc_array(m, sizeof *p->rb);
    p->group = mm_alloc_array(m, sizeof *p->group);
    p->atoms = mm_calloc_array(m, sizeof *p->atoms);
    return p->a && p->b && p->ra && p->rb && p->group && p->atoms ? 0 : -1;
}

/* A residue's rigid group is the selection index of its first atom:
 * start[i] for each selected atom, in one pass (walking back from every
 * atom was quadratic in the size of a residue, and an XYZ file is one). */
static size_t *residue_starts(const mm_match_input *s)
{
    size_t *start = mm_alloc_array(s->sel->n, sizeof *start);
    for (size_t i = 0; start && i < s->sel->n; i++) {
        const mm_atom *a = &s->mol->atoms[s->sel->atom[i]];
        const mm_atom *p = i ? &s->mol->atoms[s->sel->atom[i - 1]] : NULL;
        start[i] = p && !strcmp(p->chain, a->chain) && p->resseq == a->resseq
                   && p->icode == a->icode ? start[i - 1] : i;
    }
    return start;
}

/* Bonds of each side's selected atoms (at its sphere centres). */
static int side_bonds(const mm_match_input *s, mm_bond **bonds, size_t *nbonds, mm_err *err)
{
    return mm_bonds_infer(s->mol, s->sel->atom, s->sel->n, s->sph->xyz, bonds, nbonds, err);
}

/* The particles' bonds: bonded on both sides (see mm_bonds_join). */
static int particle_bonds(const mm_match_input *a, const mm_match_input *b,
                          const mm_match_result *r, mm_particles *p, mm_err *err)
{
    mm_bond *ba = NULL, *bb = NULL;
    size_t nba = 0, nbb = 0, m = r->n ? r->n : 1;
    size_t *pa = mm_alloc_array(m, sizeof *pa), *pb = mm_alloc_array(m, sizeof *pb);
    int rc = pa && pb ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; !rc && k < r->n; k++) {
        pa[k] = r->pairs[k].a;
        pb[k] = r->pairs[k].b;
    }
    if (!rc && !(rc = side_bonds(a, &ba, &nba, err)) && !(rc = side_bonds(b, &bb, &nbb, err)))
        rc = mm_bonds_join(r->n, pa, pb, a->sel->n, ba, nba, b->sel->n, bb, nbb, &p->bonds,
                           &p->nbonds, err);
    free(pa);
    free(pb);
    free(ba);
    free(bb);
    return rc;
}

int mm_particles_from_atoms(const mm_match_input *a, const mm_match_input *b,
                            const mm_match_result *r, mm_particles *p, mm_err *err)
{
    size_t *start = residue_starts(a);
    if (!start || particles_alloc(p, r->n)) {
        free(start);
        goto nomem;
    }
    for (size_t k = 0; k < r->n; k++) {
        size_t ia = r->pairs[k].a, ib = r->pairs[k].b;
        memcpy(p->a + 3 * k, a->sph->xyz + 3 * ia, 3 * sizeof *p->a);
        memcpy(p->b + 3 * k, b->sph->xyz + 3 * ib, 3 * sizeof *p->b);
        p->ra[k] = a->sph->r[ia];
        p->rb[k] = b->sph->r[ib];
        p->group[k] = start[ia];
        p->atoms[k] = a->mol->atoms[a->sel->atom[ia]];
        p->atoms[k].serial = (int)k + 1;
    }
    free(start);
    int rc = particle_bonds(a, b, r, p, err);
    if (rc)
        mm_particles_free(p);
    return rc;
nomem:
    mm_particles_free(p);
    return mm_err_set(err, MM_ENOMEM, "out of memory");
}

int mm_particles_from_level(const mm_match_result *r, const mm_match_level *lv, mm_particles *p,
                            mm_err *err)
{
    if (particles_alloc(p, lv->n)) {
        mm_particles_free(p);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    for (size_t k = 0; k < lv->n; k++) {
        const mm_hnode *na = &r->ha->level[lv->level_a][lv->pairs[k].a];
        const mm_hnode *nb = &r->hb->level[lv->level_b][lv->pairs[k].b];
        memcpy(p->a + 3 * k, na->c, 3 * sizeof *p->a);
        memcpy(p->b + 3 * k, nb->c, 3 * sizeof *p->b);
        p->ra[k] = na->r;
        p->rb[k] = nb->r;
        p->group[k] = MM_MORPH_NOGROUP;
        mm_atom *at = &p->atoms[k];
        at->serial = (int)k + 1;
        snprintf(at->name, sizeof at->name, "S");
        snprintf(at->name_raw, sizeof at->name_raw, " S  ");
        snprintf(at->resname, sizeof at->resname, "SPH");
        snprintf(at->element, sizeof at->element, "X");
        at->altloc = at->icode = ' ';
        at->hetatm = 1;
        at->resseq = (int)(lv->pairs[k].a % 10000) + 1;
        at->occupancy = 1;
        at->bfactor = na->r;
    }
    return MM_OK;
}

void mm_particles_morph_input(const mm_particles *p, const mm_match_result *r, int atoms,
                              mm_morph_input *in)
{
    mm_morph_input t = {p->n, p->a, p->b, p->ra, p->rb, p->group, p->bonds, p->nbonds, r->xf,
                        {0, 0, 0}, NULL};
    size_t k = 0;
    t.atoms = p->atoms;   /* the domains read backbone names */
    for (size_t i = 0; i < r->n && atoms; i++)
        if (r->rigid[i]) {
            for (int d = 0; d < 3; d++)
                t.pivot[d] += p->a[3 * i + d];
            k++;
        }
    for (int d = 0; d < 3 && k; d++)
        t.pivot[d] /= (double)k;
    *in = t;
}

int mm_particles_progressive(const mm_match_result *r, const mm_spheres *sph_a,
                             const mm_spheres *sph_b, const mm_morph_input *in, int lod,
                             mm_morph_result *mr, mm_geomorph_result **g, double *t_hierarchy,
                             mm_err *err)
{
    mm_hierarchy *own_a = NULL, *own_b = NULL;
    const mm_hierarchy *ha = r->ha, *hb = r->hb;
    double t0 = mm_clock_now();
    int rc = ha ? MM_OK : mm_hierarchy_build(sph_a, &own_a, err);
    if (!rc && !ha)
        ha = own_a;
    if (!rc && !hb && !(rc = mm_hierarchy_build(sph_b, &own_b, err)))
        hb = own_b;
    *t_hierarchy = mm_clock_now() - t0;
    if (!rc && lod >= 0 && (size_t)lod >= ha->nlevels)
        rc = mm_err_set(err, MM_EINVAL, "start level %d: A's hierarchy has levels 0 to %zu", lod,
                        ha->nlevels - 1);
    if (!rc) {
        size_t start = lod >= 0 ? (size_t)lod : mm_geomorph_start_level(ha, 64);
        mm_geomorph_input gi = {ha, hb, r->n, r->pairs, in->xf,
                                {in->pivot[0], in->pivot[1], in->pivot[2]}, start, mr->frames,
                                mr->xyz};
        rc = mm_geomorph_run(&gi, g, err);
    }
    if (!rc) {
        free(mr->xyz);
        free(mr->r);
        mr->xyz = (*g)->xyz;
        mr->r = (*g)->r;
        (*g)->xyz = (*g)->r = NULL;
    }
    mm_hierarchy_free(own_a);
    mm_hierarchy_free(own_b);
    return rc;
}
