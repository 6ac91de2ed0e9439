/* core/match_names.c — pairing by names and by sequence (see core/match.h). */
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/match_impl.h"
#include "core/seqalign.h"

/* ---- keys ---- */

static const mm_atom *atom_of(const mm_match_input *in, size_t i)
{
    return &in->mol->atoms[in->sel->atom[i]];
}

/* Residue identity: chain, number, insertion code, name. */
static int residue_cmp(const mm_atom *x, const mm_atom *y)
{
    int c = strcmp(x->chain, y->chain);
    if (c)
        return c;
    if (x->resseq != y->resseq)
        return x->resseq < y->resseq ? -1 : 1;
    if (x->icode != y->icode)
        return x->icode < y->icode ? -1 : 1;
    return strcmp(x->resname, y->resname);
}

static int key_cmp(const mm_atom *x, const mm_atom *y)
{
    int c = residue_cmp(x, y);
    return c ? c : strcmp(x->name, y->name);
}

typedef struct key_item {
    const mm_atom *atom;
    size_t idx;
} key_item;

static int key_item_cmp(const void *p, const void *q)
{
    const key_item *x = p, *y = q;
    int c = key_cmp(x->atom, y->atom);
    if (c)
        return c;
    return x->idx < y->idx ? -1 : (x->idx > y->idx);
}

/* The atoms of in whose residue passes keep (NULL: all), sorted by key. */
static key_item *sorted_keys(const mm_match_input *in,
                             int (*keep)(const mm_atom *), size_t *n)
{
    key_item *v = mm_alloc_array(in->sel->n + 1, sizeof *v);
    if (!v)
        return NULL;
    size_t m = 0;
    for (size_t i = 0; i < in->sel->n; i++) {
        const mm_atom *at = atom_of(in, i);
        if (!keep || keep(at))
            v[m++] = (key_item){at, i};
    }
    qsort(v, m, sizeof *v, key_item_cmp);
    *n = m;
    return v;
}

/* Merges two sorted key lists: equal keys pair k-th with k-th. */
static int merge_keys(const key_item *ka, size_t na, const key_item *kb,
                      size_t nb, mm_pairvec *out, size_t *unique)
{
    size_t i = 0, j = 0, uniq = 0;
    while (i < na && j < nb) {
        int c = key_cmp(ka[i].atom, kb[j].atom);
        if (c) {
            if (c < 0) i++; else j++;
            continue;
        }
        size_t ei = i, ej = j;
        while (ei < na && key_cmp(ka[ei].atom, ka[i].atom) == 0) ei++;
        while (ej < nb && key_cmp(kb[ej].atom, kb[j].atom) == 0) ej++;
        uniq += (ei - i == 1 && ej - j == 1);
        for (size_t k = 0; i + k < ei && j + k < ej; k++)
            if (mm_pairvec_push(out, ka[i + k].idx, kb[j + k].idx))
                return -1;
        i = ei;
        j = ej;
    }
    if (unique)
        *unique = uniq;
    return 0;
}

static int names_filtered(const mm_match_input *a, const mm_match_input *b,
                          int (*keep)(const mm_atom *), mm_pairvec *out,
                          size_t *unique, mm_err *err)
{
    size_t na, nb;
    key_item *ka = sorted_keys(a, keep, &na), *kb = sorted_keys(b, keep, &nb);
    int rc = MM_OK;
    if (!ka || !kb || merge_keys(ka, na, kb, nb, out, unique))
        rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
    free(ka);
    free(kb);
    return rc;
}

int mm_match_by_names(const mm_match_input *a, const mm_match_input *b,
                      mm_pairvec *out, size_t *unique, mm_err *err)
{
    int rc = names_filtered(a, b, NULL, out, unique, err);
    if (rc == MM_OK)
        mm_pairvec_sort(out);
    return rc;
}

/* ---- residue conflicts ---- */

/* Chain, number and insertion code only. */
static int position_cmp(const void *p, const void *q)
{
    const key_item *x = p, *y = q;
    int c = strcmp(x->atom->chain, y->atom->chain);
    if (c)
        return c;
    if (x->atom->resseq != y->atom->resseq)
        return x->atom->resseq < y->atom->resseq ? -1 : 1;
    if (x->atom->icode != y->atom->icode)
        return x->atom->icode < y->atom->icode ? -1 : 1;
    return x->idx < y->idx ? -1 : (x->idx > y->idx);
}

/* The first atom of every polymer residue, sorted by position. */
static key_item *residue_starts(const mm_match_input *in, size_t *n)
{
    key_item *v = mm_alloc_array(in->sel->n + 1, sizeof *v);
    if (!v)
        return NULL;
    size_t m = 0;
    for (size_t i = 0; i < in->sel->n; i++) {
        const mm_atom *at = atom_of(in, i);
        if (i > 0 && residue_cmp(at, atom_of(in, i - 1)) == 0)
            continue;
        if (mm_mol_is_polymer_residue(at->resname))
            v[m++] = (key_item){at, i};
    }
    qsort(v, m, sizeof *v, position_cmp);
    *n = m;
    return v;
}

int mm_match_residue_conflicts(const mm_match_input *a,
                               const mm_match_input *b, size_t *out,
                               mm_err *err)
{
    size_t na, nb, i = 0, j = 0, bad = 0;
    key_item *ka = residue_starts(a, &na), *kb = residue_starts(b, &nb);
    if (!ka || !kb) {
        free(ka);
        free(kb);
        return mm_err_set(err, MM_ENOMEM, "match: out of memory");
    }
    while (i < na && j < nb) {
        key_item x = ka[i], y = kb[j];
        x.idx = y.idx = 0;
        int c = position_cmp(&x, &y);
        if (c == 0)
            bad += strcmp(ka[i].atom->resname, kb[j].atom->resname) != 0;
        if (c <= 0) i++;
        if (c >= 0) j++;
    }
    free(ka);
    free(kb);
    *out = bad;
    return MM_OK;
}

/* ---- residues and chains ---- */

typedef struct residue {
    size_t first, count;   /* selection positions first .. first+count */
    char code;             /* one-letter code; 0 for a non-polymer residue */
    int nucleic;
} residue;

typedef struct chain {
    char id[2];
    int nucleic;
    size_t n;              /* polymer residues */
    size_t *res;           /* indices into the side's residue array */
    char *seq;             /* n letters + NUL */
    int paired;
} chain;

typedef struct side {
    const mm_match_input *in;
    residue *res;
    size_t nres, npoly, poly_atoms;
    chain *ch;
    size_t nch;
} side;

static void side_free(side *s)
{
    for (size_t k = 0; k < s->nch; k++) {
        free(s->ch[k].res);
        free(s->ch[k].seq);
    }
    free(s->ch);
    free(s->res);
}

static void classify(residue *r, const mm_atom *at)
{
    r->code = 0;
    r->nucleic = 0;
    if (!mm_mol_is_polymer_residue(at->resname))
        return;
    char nc = mm_seqalign_nucleotide_code(at->resname);
    if (nc) {
        r->code = nc;
        r->nucleic = 1;
    } else {
        r->code = mm_seqalign_residue_code(at->resname);
    }
}

/* Consecutive selected atoms of one residue form one residue. */
static int split_residues(side *s)
{
    size_t n = s->in->sel->n;
    s->res = mm_alloc_array(n + 1, sizeof *s->res);
    if (!s->res)
        return -1;
    for (size_t i = 0; i < n; i++) {
        const mm_atom *at = atom_of(s->in, i);
        if (s->nres && residue_cmp(at, atom_of(s->in, i - 1)) == 0) {
            s->res[s->nres - 1].count++;
            continue;
        }
        residue *r = &s->res[s->nres++];
        r->first = i;
        r->count = 1;
        classify(r, at);
    }
    for (size_t k = 0; k < s->nres; k++)
        if (s->res[k].code) {
            s->npoly++;
            s->poly_atoms += s->res[k].count;
        }
    return 0;
}

static chain *find_chain(side *s, const char *id)
{
    for (size_t k = 0; k < s->nch; k++)
        if (strcmp(s->ch[k].id, id) == 0)
            return &s->ch[k];
    return NULL;
}

/* Polymer residues grouped by chain id, in order of first appearance. */
static int build_chains(side *s)
{
    s->ch = mm_calloc_array(s->nres + 1, sizeof *s->ch);
    if (!s->ch)
        return -1;
    for (size_t k = 0; k < s->nres; k++) {
        if (!s->res[k].code)
            continue;
        const char *id = atom_of(s->in, s->res[k].first)->chain;
        chain *c = find_chain(s, id);
        if (!c) {
            c = &s->ch[s->nch++];
            memcpy(c->id, id, sizeof c->id);
            c->res = mm_alloc_array(s->npoly + 1, sizeof *c->res);
            c->seq = mm_alloc_array(s->npoly + 1, 1);
            if (!c->res || !c->seq)
                return -1;
        }
        c->res[c->n] = k;
        c->seq[c->n++] = s->res[k].code;
        c->nucleic += s->res[k].nucleic ? 1 : -1;
    }
    for (size_t k = 0; k < s->nch; k++) {
        s->ch[k].seq[s->ch[k].n] = 0;
        s->ch[k].nucleic = s->ch[k].nucleic > 0;
    }
    return 0;
}

static int side_init(side *s, const mm_match_input *in)
{
    memset(s, 0, sizeof *s);
    s->in = in;
    return split_residues(s) || build_chains(s) ? -1 : 0;
}

/* ---- alignment ---- */

static int align_chains(const chain *x, const chain *y, mm_seqalign **out,
                        mm_err *err)
{
    mm_seqalign_opts so;
    mm_seqalign_opts_default(&so);
    so.kind = x->nucleic ? MM_SEQ_NUCLEIC : MM_SEQ_PROTEIN;
    return mm_seqalign_global(x->seq, y->seq, &so, out, err);
}

/* Atoms of two aligned residues by name, each atom used once. */
static int pair_residue_atoms(const side *sa, const residue *ra,
                              const side *sb, const residue *rb,
                              mm_pairvec *out)
{
    unsigned char used[64] = {0};
    for (size_t i = 0; i < ra->count; i++) {
        const char *name = atom_of(sa->in, ra->first + i)->name;
        for (size_t j = 0; j < rb->count; j++) {
            if (j < sizeof used && used[j])
                continue;
            if (strcmp(name, atom_of(sb->in, rb->first + j)->name) == 0) {
                if (j < sizeof used)
                    used[j] = 1;
                if (mm_pairvec_push(out, ra->first + i, rb->first + j))
                    return -1;
                break;
            }
        }
    }
    return 0;
}

static int pair_chain(side *sa, chain *ca, side *sb, chain *cb,
                      mm_pairvec *out, mm_seq_stats *st, mm_err *err)
{
    mm_seqalign *al = NULL;
    int rc = align_chains(ca, cb, &al, err);
    if (rc != MM_OK)
        return rc;
    ca->paired = cb->paired = 1;
    st->chains_paired++;
    st->residues_aligned += al->n_aligned;
    st->identical += al->n_identical;
    for (size_t i = 0; i < ca->n; i++) {
        if (al->a_to_b[i] < 0)
            continue;
        const residue *ra = &sa->res[ca->res[i]];
        const residue *rb = &sb->res[cb->res[al->a_to_b[i]]];
        if (pair_residue_atoms(sa, ra, sb, rb, out)) {
            rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
            break;
        }
    }
    mm_seqalign_free(al);
    return rc;
}

/* Chains left after pairing by id: the best-scoring pair first (ties by
 * index), until no pair of the same kind with a positive score is left. */
static int pair_leftover_chains(side *sa, side *sb, mm_pairvec *out,
                                mm_seq_stats *st, mm_err *err)
{
    for (;;) {
        double best = 0.0;
        size_t bi = 0, bj = 0;
        int found = 0;
        for (size_t i = 0; i < sa->nch; i++)
            for (size_t j = 0; j < sb->nch; j++) {
                chain *x = &sa->ch[i], *y = &sb->ch[j];
                if (x->paired || y->paired || x->nucleic != y->nucleic)
                    continue;
                mm_seqalign *al = NULL;
                int rc = align_chains(x, y, &al, err);
                if (rc != MM_OK)
                    return rc;
                if (al->score > best) {
                    best = al->score;
                    bi = i;
                    bj = j;
                    found = 1;
                }
                mm_seqalign_free(al);
            }
        if (!found)
            return MM_OK;
        int rc = pair_chain(sa, &sa->ch[bi], sb, &sb->ch[bj], out, st, err);
        if (rc != MM_OK)
            return rc;
    }
}

static int pair_all_chains(side *sa, side *sb, mm_pairvec *out,
                           mm_seq_stats *st, mm_err *err)
{
    for (size_t i = 0; i < sa->nch; i++) {
        chain *cb = find_chain(sb, sa->ch[i].id);
        if (!cb || cb->paired || cb->nucleic != sa->ch[i].nucleic)
            continue;
        int rc = pair_chain(sa, &sa->ch[i], sb, cb, out, st, err);
        if (rc != MM_OK)
            return rc;
    }
    return pair_leftover_chains(sa, sb, out, st, err);
}

static int not_polymer(const mm_atom *at)
{
    return !mm_mol_is_polymer_residue(at->resname);
}

static void seq_stats_finish(const side *sa, const side *sb, mm_seq_stats *st)
{
    size_t na = sa->in->sel->n, nb = sb->in->sel->n;
    st->polymer_a = sa->npoly;
    st->polymer_b = sb->npoly;
    st->polymers = sa->npoly >= 2 && sb->npoly >= 2 &&
                   2 * sa->poly_atoms >= na && 2 * sb->poly_atoms >= nb;
    size_t m = sa->npoly < sb->npoly ? sa->npoly : sb->npoly;
    st->coverage = m ? (double)st->residues_aligned / (double)m : 0.0;
    st->identity = st->residues_aligned
                   ? (double)st->identical / (double)st->residues_aligned
                   : 0.0;
}

int mm_match_by_sequence(const mm_match_input *a, const mm_match_input *b,
                         mm_pairvec *out, mm_seq_stats *st, mm_err *err)
{
    side sa, sb;
    memset(st, 0, sizeof *st);
    int rc = MM_OK;
    int fa = side_init(&sa, a), fb = side_init(&sb, b);
    if (fa || fb) {
        rc = mm_err_set(err, MM_ENOMEM, "match: out of memory");
        goto done;
    }
    rc = pair_all_chains(&sa, &sb, out, st, err);
    if (rc == MM_OK)
        rc = names_filtered(a, b, not_polymer, out, NULL, err);
    if (rc != MM_OK)
        goto done;
    seq_stats_finish(&sa, &sb, st);
    mm_pairvec_sort(out);
done:
    side_free(&sa);
    side_free(&sb);
    return rc;
}
