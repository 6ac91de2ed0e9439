#include "core/select.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/elements.h"

void mm_policy_default(mm_policy *p)
{
    memset(p, 0, sizeof *p);
    p->model = 1;
}

void mm_selection_free(mm_selection *s)
{
    if (!s)
        return;
    free(s->atom);
    free(s);
}

/* 1 when id is one of the comma-separated ids of list. */
static int in_list(const char *list, const char *id)
{
    size_t n = strlen(id);
    for (const char *p = list;;) {
        const char *end = strchr(p, ',');
        size_t k = end ? (size_t)(end - p) : strlen(p);
        if (k == n && strncmp(p, id, n) == 0)
            return 1;
        if (!end)
            return 0;
        p = end + 1;
    }
}

/* The --chain rule (core/select.h): a list with commas names whole ids; a
 * word without commas is one id when some atom of the model has it, else
 * a run of one-character ids ("AB" = A and B, as before mmCIF). */
static int chains_are_letters(const mm_mol *m, const mm_model *md, const char *chains)
{
    if (!chains || strchr(chains, ','))
        return 0;
    for (size_t i = 0; i < md->count; i++)
        if (!strcmp(m->atoms[md->first + i].chain, chains))
            return 0;
    return 1;
}

static int chain_wanted(const char *chains, int letters, const mm_atom *a)
{
    if (!chains)
        return 1;
    if (!letters)
        return in_list(chains, a->chain);
    if (a->chain[0] && a->chain[1])
        return 0;
    char c = a->chain[0] ? a->chain[0] : ' ';
    return strchr(chains, c) != NULL;
}

static int is_hydrogen(const mm_atom *a)
{
    return mm_element_number(a->element) == 1;
}

/* An altloc atom's identity, copied so that plain qsort can order it:
 * chain, residue, icode, name, then file position so that ties keep the
 * first. */
typedef struct alt_key {
    char chain[5];
    char icode;
    char name[5];
    int resseq;
    size_t index;
    double occupancy;
} alt_key;

static int by_identity(const void *pa, const void *pb)
{
    const alt_key *a = pa, *b = pb;
    int c = strcmp(a->chain, b->chain);
    if (!c)
        c = (a->resseq > b->resseq) - (a->resseq < b->resseq);
    if (!c)
        c = (a->icode > b->icode) - (a->icode < b->icode);
    if (!c)
        c = strcmp(a->name, b->name);
    if (!c)
        c = (a->index > b->index) - (a->index < b->index);
    return c;
}

static int same_identity(const alt_key *a, const alt_key *b)
{
    return !strcmp(a->chain, b->chain) && a->resseq == b->resseq && a->icode == b->icode
        && !strcmp(a->name, b->name);
}

/* Marks in drop[] (indexed from the model's first atom) every altloc atom
 * but the most occupied of its identity.  Returns the number dropped or
 * (size_t)-1 when out of memory. */
static size_t drop_altlocs(const mm_mol *m, const mm_model *md, unsigned char *drop)
{
    size_t k = 0, dropped = 0;
    alt_key *keys = mm_alloc_array(md->count, sizeof *keys);
    if (!keys)
        return (size_t)-1;
    for (size_t i = 0; i < md->count; i++) {
        const mm_atom *a = &m->atoms[md->first + i];
        if (a->altloc == ' ' || a->altloc == '\0')
            continue;
        alt_key *key = &keys[k++];
        memcpy(key->chain, a->chain, sizeof key->chain);
        memcpy(key->name, a->name, sizeof key->name);
        key->icode = a->icode;
        key->resseq = a->resseq;
        key->index = i;
        key->occupancy = a->occupancy;
    }
    qsort(keys, k, sizeof *keys, by_identity);
    for (size_t g = 0; g < k;) {
        size_t end = g + 1, best = g;
        while (end < k && same_identity(&keys[g], &keys[end])) {
            if (keys[end].occupancy > keys[best].occupancy)
                best = end;
            end++;
        }
        for (size_t j = g; j < end; j++)
            if (j != best) {
                drop[keys[j].index] = 1;
                dropped++;
            }
        g = end;
    }
    free(keys);
    return dropped;
}

/* The atoms of model md that both selections (either may be NULL) select,
 * as a mask over the model. */
static int select_mask(const mm_mol *m, const mm_model *md, const mm_atomsel *a,
                       const mm_atomsel *b, unsigned char **out, mm_err *err)
{
    size_t n = md->count ? md->count : 1;
    unsigned char *mask = mm_alloc_array(n, 1), *other = b ? mm_alloc_array(n, 1) : NULL;
    int rc = mask && (!b || other) ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    if (!rc)
        rc = a ? mm_atomsel_eval(a, m, md->first, md->count, mask, err)
               : (memset(mask, 1, n), MM_OK);
    if (!rc && b)
        rc = mm_atomsel_eval(b, m, md->first, md->count, other, err);
    for (size_t i = 0; !rc && b && i < md->count; i++)
        mask[i] = mask[i] && other[i];
    free(other);
    if (rc) {
        free(mask);
        return rc;
    }
    *out = mask;
    return MM_OK;
}

static int mentions(const mm_policy *p, int what)
{
    return (p->select && mm_atomsel_mentions(p->select, what))
        || (p->input_select && mm_atomsel_mentions(p->input_select, what));
}

int mm_select(const mm_mol *m, const mm_policy *p, mm_selection **out, mm_err *err)
{
    if (p->model < 1 || (size_t)p->model > m->nmodels)
        return mm_err_set(err, MM_EINVAL, "%s: no model %d (the file has %zu)", m->source,
                          p->model, m->nmodels);
    const mm_model *md = &m->models[p->model - 1];
    unsigned char *picked = NULL;
    int rc;
    mm_selection *s = calloc(1, sizeof *s);
    unsigned char *drop = mm_calloc_array(md->count, 1);
    if (s)
        s->atom = mm_alloc_array(md->count, sizeof *s->atom);
    if (!s || !drop || !s->atom)
        goto nomem;
    s->model_atoms = md->count;
    if ((s->dropped_altloc = drop_altlocs(m, md, drop)) == (size_t)-1)
        goto nomem;
    int letters = chains_are_letters(m, md, p->chains);
    if ((p->select || p->input_select)
        && (rc = select_mask(m, md, p->select, p->input_select, &picked, err)))
        goto fail;
    int water = p->keep_water || mentions(p, MM_ATOMSEL_WATER);
    int hydrogens = p->keep_hydrogens || mentions(p, MM_ATOMSEL_HYDROGEN);
    for (size_t i = 0; i < md->count; i++) {
        const mm_atom *a = &m->atoms[md->first + i];
        if (drop[i])
            continue;
        if (!water && mm_mol_is_water(a->resname))
            s->dropped_water++;
        else if (!hydrogens && is_hydrogen(a))
            s->dropped_hydrogens++;
        else if (!chain_wanted(p->chains, letters, a))
            s->dropped_chain++;
        else if (picked && !picked[i])
            s->dropped_select++;
        else
            s->atom[s->n++] = md->first + i;
    }
    free(drop);
    free(picked);
    if (s->n == 0 && !p->allow_empty) {
        mm_selection_free(s);
        return mm_err_set(err, MM_EEMPTY, "%s: no atoms left after the atom policy (model %d%s%s%s%s%s)",
                          m->source, p->model, water ? "" : ", no water",
                          hydrogens ? "" : ", no hydrogens", p->chains ? ", chains" : "",
                          p->select || p->input_select ? ", selection " : "",
                          p->select ? mm_atomsel_text(p->select)
                                    : p->input_select ? mm_atomsel_text(p->input_select) : "");
    }
    *out = s;
    return MM_OK;
nomem:
    rc = mm_err_set(err, MM_ENOMEM, "out of memory");
fail:
    free(drop);
    free(picked);
    mm_selection_free(s);
    return rc;
}

static void note_missing(char *missing, size_t size, const char *sym)
{
    char word[8];
    if (!missing || !size)
        return;
    snprintf(word, sizeof word, " %s ", sym);
    char padded[1024];
    snprintf(padded, sizeof padded, " %s ", missing);
    if (strstr(padded, word))
        return;
    size_t n = strlen(missing);
    snprintf(missing + n, size - n, "%s%s", n ? " " : "", sym);
}

int mm_select_spheres(const mm_mol *m, const mm_selection *sel, double probe,
                      mm_spheres **out, char *missing, size_t missing_size, mm_err *err)
{
    mm_spheres *s;
    int rc = mm_spheres_create(sel->n, &s, err);
    if (rc)
        return rc;
    if (missing && missing_size)
        missing[0] = '\0';
    for (size_t i = 0; i < sel->n; i++) {
        const mm_atom *a = &m->atoms[sel->atom[i]];
        double r = a->radius;
        if (r <= 0) {
            r = mm_element_bondi(mm_element_number(a->element));
            if (r <= 0) {
                r = MM_DEFAULT_RADIUS;
                note_missing(missing, missing_size, a->element);
            }
        }
        memcpy(&s->xyz[3 * i], a->xyz, sizeof a->xyz);
        s->r[i] = r + probe;
        s->atom[i] = sel->atom[i];
    }
    *out = s;
    return MM_OK;
}
