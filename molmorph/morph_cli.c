#include "molmorph/morph_cli.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "formats/lines.h"

void mm_side_free(mm_side *s)
{
    mm_spheres_free(s->sph);
    mm_selection_free(s->sel);
    mm_mol_free(s->mol);
    memset(s, 0, sizeof *s);
}

/* "chain/resseq/name" → the sphere of the selected atom it names. */
static long find_atom(const mm_side *s, const char *spec)
{
    char chain[8], name[8];
    int resseq;
    const char *a = strchr(spec, '/'), *b = a ? strchr(a + 1, '/') : NULL;
    if (!a || !b || (size_t)(a - spec) >= sizeof chain || strlen(b + 1) >= sizeof name)
        return -2;
    snprintf(chain, sizeof chain, "%.*s", (int)(a - spec), spec);
    char *end;
    resseq = (int)strtol(a + 1, &end, 10);
    if (end != b)
        return -2;
    snprintf(name, sizeof name, "%s", b + 1);
    for (size_t i = 0; i < s->sel->n; i++) {
        const mm_atom *at = &s->mol->atoms[s->sel->atom[i]];
        if (!strcmp(at->chain, chain) && at->resseq == resseq && !strcmp(at->name, name))
            return (long)i;
    }
    return -1;
}

int mm_morph_parse_pair(const char *text, const mm_side *a, const mm_side *b, size_t out[2],
                        mm_err *err)
{
    char left[128];
    const char *eq = strchr(text, '=');
    if (!eq || strncmp(text, "A:", 2) || strncmp(eq + 1, "B:", 2) || (size_t)(eq - text) >= sizeof left)
        return mm_err_set(err, MM_EINVAL, "pair '%s' is not 'A:chain/resseq/name=B:chain/resseq/name'",
                          text);
    snprintf(left, sizeof left, "%.*s", (int)(eq - text - 2), text + 2);
    long ia = find_atom(a, left), ib = find_atom(b, eq + 3);
    if (ia == -2 || ib == -2)
        return mm_err_set(err, MM_EINVAL, "pair '%s' is not 'A:chain/resseq/name=B:chain/resseq/name'",
                          text);
    if (ia < 0 || ib < 0)
        return mm_err_set(err, MM_EINVAL, "pair '%s': no such atom in %s", text,
                          ia < 0 ? "A" : "B");
    out[0] = (size_t)ia;
    out[1] = (size_t)ib;
    return MM_OK;
}

int mm_morph_read_pairs(const char *path, const mm_side *a, const mm_side *b,
                        size_t (**pairs)[2], size_t *n, mm_err *err)
{
    mm_lines *r = NULL;
    const char *line;
    size_t len;
    int rc = mm_lines_open(path, &r, err);
    while (!rc && (rc = mm_lines_next(r, &line, &len, err)) == MM_OK) {
        char buf[256];
        snprintf(buf, sizeof buf, "%s", line);
        char *s = buf;
        while (*s == ' ' || *s == '\t')
            s++;
        for (size_t k = strlen(s); k && (s[k - 1] == ' ' || s[k - 1] == '\t');)
            s[--k] = '\0';
        if (!*s || *s == '#')
            continue;
        size_t (*np)[2] = mm_realloc_array(*pairs, *n + 1, sizeof *np);
        if (!np) {
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
            break;
        }
        *pairs = np;
        mm_err e;
        if (mm_morph_parse_pair(s, a, b, np[*n], &e)) {
            rc = mm_err_set(err, MM_EPARSE, "%s:%zu: %s", path, mm_lines_number(r), e.msg);
            break;
        }
        (*n)++;
    }
    if (rc == MM_EEMPTY)
        rc = MM_OK;
    mm_lines_close(r);
    return rc;
}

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

/* A residue's rigid group is the selection index of its first atom. */
static size_t residue_group(const mm_side *s, size_t i)
{
    const mm_atom *a = &s->mol->atoms[s->sel->atom[i]];
    while (i > 0) {
        const mm_atom *p = &s->mol->atoms[s->sel->atom[i - 1]];
        if (strcmp(p->chain, a->chain) || p->resseq != a->resseq || p->icode != a->icode)
            break;
        i--;
    }
    return i;
}

int mm_particles_from_atoms(const mm_side *a, const mm_side *b, const mm_match_result *r,
                            mm_particles *p, mm_err *err)
{
    if (particles_alloc(p, r->n))
        goto nomem;
    size_t *idx = mm_alloc_array(r->n, sizeof *idx);
    if (!idx)
        goto nomem;
    for (size_t k = 0; k < r->n; k++) {
        size_t ia = r->pairs[k].a, ib = r->pairs[k].b;
        memcpy(p->a + 3 * k, a->sph->xyz + 3 * ia, 3 * sizeof *p->a);
        memcpy(p->b + 3 * k, b->sph->xyz + 3 * ib, 3 * sizeof *p->b);
        p->ra[k] = a->sph->r[ia];
        p->rb[k] = b->sph->r[ib];
        p->group[k] = residue_group(a, ia);
        p->atoms[k] = a->mol->atoms[a->sel->atom[ia]];
        p->atoms[k].serial = (int)k + 1;
        idx[k] = a->sel->atom[ia];
    }
    int rc = mm_bonds_infer(a->mol, idx, r->n, p->a, &p->bonds, &p->nbonds, err);
    free(idx);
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

static json_t *matrix_json(const double *R)
{
    return json_pack("[[f,f,f],[f,f,f],[f,f,f]]", R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7],
                     R[8]);
}

static json_t *match_json(const mm_match_result *r)
{
    json_t *m = json_pack("{s:s,s:s,s:I}", "mode", mm_match_mode_name(r->mode), "why", r->why,
                          "symmetric_swaps", (json_int_t)r->symmetric_swaps);
    if (r->mode == MM_MATCH_SEQUENCE)
        json_object_set_new(m, "sequence", json_pack("{s:i,s:f,s:f}", "residues_aligned",
                            (int)r->residues_aligned, "coverage", r->seq_coverage, "identity",
                            r->seq_identity));
    if (r->mode == MM_MATCH_SHAPE)
        json_object_set_new(m, "overlap", json_real(r->overlap));
    return m;
}

/* "progressive": the start level, A's spheres there, and every frame's
 * level index in frame order. */
static json_t *progressive_json(const mm_geomorph_result *g)
{
    json_t *levels = json_array();
    for (size_t f = 0; f < g->frames; f++)
        json_array_append_new(levels, json_integer((json_int_t)g->level[f]));
    return json_pack("{s:i,s:i,s:o}", "start_level", (int)g->start_level, "start_spheres",
                     (int)g->start_spheres, "levels", levels);
}

json_t *mm_morph_report(const char *a, const char *b, const mm_match_result *r,
                        const mm_morph_result *m, const mm_particles *p,
                        const mm_geomorph_result *g, const mm_morph_times *t)
{
    json_t *pairs = json_array();
    for (size_t k = 0; k < r->n; k++)
        json_array_append_new(pairs, json_pack("[i,i]", (int)r->pairs[k].a, (int)r->pairs[k].b));
    json_t *o = json_pack("{s:s,s:s,s:o}", "a", a, "b", b, "match", match_json(r));
    json_object_set_new(o, "transform", json_pack("{s:o,s:[f,f,f],s:f}", "rotation",
                        matrix_json(r->xf.R), "translation", r->xf.t[0], r->xf.t[1], r->xf.t[2],
                        "scale", r->xf.scale));
    json_object_set_new(o, "rmsd_before", json_real(r->rmsd_before));
    json_object_set_new(o, "rmsd_after", json_real(r->rmsd_after));
    json_object_set_new(o, "rmsd_rigid", json_real(r->rmsd_rigid));
    json_object_set_new(o, "rigid_atoms", json_integer((json_int_t)r->n_rigid));
    json_object_set_new(o, "one_to_one", json_integer((json_int_t)r->n_one_to_one));
    json_object_set_new(o, "one_to_many", json_integer((json_int_t)r->n_one_to_many));
    json_object_set_new(o, "unmatched", json_pack("[i,i]", (int)r->unmatched_a, (int)r->unmatched_b));
    if (r->have_names) {
        json_object_set_new(o, "name_agreement", json_real(r->name_agreement));
        json_object_set_new(o, "same_residue", json_real(r->same_residue));
    }
    json_object_set_new(o, "frames", json_integer((json_int_t)m->frames));
    json_object_set_new(o, "particles", json_integer((json_int_t)p->n));
    json_object_set_new(o, "bonds", json_integer((json_int_t)p->nbonds));
    json_object_set_new(o, "max_bond_deviation", json_real(m->max_bond_dev));
    json_object_set_new(o, "max_ca_deviation", json_real(m->max_ca_dev));
    json_object_set_new(o, "linear_max_bond_deviation", json_real(m->linear_max_bond_dev));
    if (g)
        json_object_set_new(o, "progressive", progressive_json(g));
    json_object_set_new(o, "timing", json_pack("{s:f,s:f,s:f,s:f,s:f,s:f,s:f}", "hierarchy",
                        r->t_hierarchy + t->hierarchy, "signatures", r->t_signatures, "alignment", r->t_alignment,
                        "matching", r->t_matching, "frames", t->frames, "writing", t->writing,
                        "total", t->total));
    json_object_set_new(o, "pairs", pairs);
    return o;
}
