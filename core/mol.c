#include "core/mol.h"

#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

static char *dup_str(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = mm_alloc_array(n, 1);
    if (d)
        memcpy(d, s, n);
    return d;
}

int mm_mol_create(const char *source, const char *format, mm_mol **out, mm_err *err)
{
    mm_mol *m = calloc(1, sizeof *m);
    if (!m)
        goto fail;
    m->source = dup_str(source ? source : "-");
    m->format = dup_str(format ? format : "");
    if (!m->source || !m->format)
        goto fail;
    *out = m;
    return MM_OK;
fail:
    mm_mol_free(m);
    return mm_err_set(err, MM_ENOMEM, "out of memory");
}

static int grow(void **p, size_t *cap, size_t need, size_t size)
{
    if (need <= *cap)
        return 0;
    size_t n = *cap ? *cap : 64;
    while (n < need)
        n *= 2;
    void *q = mm_realloc_array(*p, n, size);
    if (!q)
        return -1;
    *p = q;
    *cap = n;
    return 0;
}

int mm_mol_add_model(mm_mol *m, int number, mm_err *err)
{
    if (grow((void **)&m->models, &m->cap_models, m->nmodels + 1, sizeof *m->models))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    m->models[m->nmodels].number = number;
    m->models[m->nmodels].first = m->natoms;
    m->models[m->nmodels].count = 0;
    m->nmodels++;
    return MM_OK;
}

int mm_mol_add_atom(mm_mol *m, const mm_atom *a, mm_err *err)
{
    if (m->nmodels == 0 && mm_mol_add_model(m, 1, err))
        return MM_ENOMEM;
    if (grow((void **)&m->atoms, &m->cap_atoms, m->natoms + 1, sizeof *m->atoms))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    m->atoms[m->natoms++] = *a;
    m->models[m->nmodels - 1].count++;
    return MM_OK;
}

int mm_mol_add_conect(mm_mol *m, int a, int b, mm_err *err)
{
    if (a == b)
        return MM_OK;
    if (a > b) {
        int t = a;
        a = b;
        b = t;
    }
    for (size_t i = m->nconect; i-- > 0 && i + 64 > m->nconect;)
        if (m->conect[i][0] == a && m->conect[i][1] == b)
            return MM_OK;
    if (grow((void **)&m->conect, &m->cap_conect, m->nconect + 1, sizeof *m->conect))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    m->conect[m->nconect][0] = a;
    m->conect[m->nconect][1] = b;
    m->nconect++;
    return MM_OK;
}

int mm_mol_copy_model(const mm_mol *m, int model, mm_mol **out, mm_err *err)
{
    mm_mol *c;
    if (model < 1 || (size_t)model > m->nmodels)
        return mm_err_set(err, MM_EINVAL, "%s: no model %d", m->source, model);
    const mm_model *md = &m->models[model - 1];
    int rc = mm_mol_create(m->source, m->format, &c, err);
    if (rc)
        return rc;
    if ((rc = mm_mol_add_model(c, md->number, err)))
        goto fail;
    c->atoms = mm_alloc_array(md->count, sizeof *c->atoms);
    if (!c->atoms || (m->title && !(c->title = dup_str(m->title)))) {
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        goto fail;
    }
    memcpy(c->atoms, m->atoms + md->first, md->count * sizeof *c->atoms);
    c->natoms = c->cap_atoms = md->count;
    c->models[0].count = md->count;
    memcpy(c->cell, m->cell, sizeof c->cell);
    c->has_cell = m->has_cell;
    *out = c;
    return MM_OK;
fail:
    mm_mol_free(c);
    return rc;
}

void mm_mol_free(mm_mol *m)
{
    if (!m)
        return;
    free(m->source);
    free(m->format);
    free(m->atoms);
    free(m->models);
    free(m->conect);
    free(m->title);
    free(m);
}

static int in_list(const char *s, const char *const *list)
{
    for (; *list; list++)
        if (strcmp(s, *list) == 0)
            return 1;
    return 0;
}

int mm_mol_is_water(const char *resname)
{
    static const char *const water[] = {
        "HOH", "WAT", "H2O", "DOD", "TIP3", "TIP4", "TIP", "SOL", "SPC", "T3P", "T4P", NULL
    };
    return in_list(resname, water);
}

int mm_mol_is_polymer_residue(const char *resname)
{
    static const char *const poly[] = {
        "ALA", "ARG", "ASN", "ASP", "CYS", "GLN", "GLU", "GLY", "HIS", "ILE", "LEU",
        "LYS", "MET", "PHE", "PRO", "SER", "THR", "TRP", "TYR", "VAL", "HSD", "HSE",
        "HSP", "HID", "HIE", "HIP", "CYX", "MSE", "SEP", "TPO", "PTR", "ASH", "GLH",
        "LYN", "SEC", "PYL", "ACE", "NME", "NH2", "A", "C", "G", "U", "T", "DA", "DC",
        "DG", "DT", "DU", "ADE", "CYT", "GUA", "URA", "THY", NULL
    };
    return in_list(resname, poly);
}
