#include "core/atomsel.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "core/alloc.h"
#include "core/elements.h"
#include "core/kdtree.h"

/* Nesting deeper than this is refused, so that the recursive parser and
 * evaluator cannot exhaust the stack on hostile input. */
#define MAX_DEPTH 200
/* The farthest "within" distance (Å) accepted. */
#define MAX_WITHIN 1000.0

enum { N_ALL, N_NONE, N_AND, N_OR, N_NOT, N_WITHIN, N_FLAG, N_STR, N_RESID, N_NUM };
enum { F_PROTEIN, F_NUCLEIC, F_LIGAND, F_HETATM, F_BACKBONE, F_SIDECHAIN, F_WATER, F_HYDROGEN };
enum { S_CHAIN, S_RESNAME, S_NAME, S_ELEMENT, S_SEGID, S_INDEX, S_SERIAL, S_RESID };

/* One value of a field: a pattern, or a range lo..hi of numbers (resid
 * ranges also carry insertion codes, ' ' for none). */
typedef struct sel_value {
    char *text;
    long lo, hi;
    char lo_ic, hi_ic;
} sel_value;

typedef struct sel_node {
    int kind, what;        /* N_*; the flag or field */
    size_t a, b;           /* children (node indices) */
    size_t first, count;   /* values */
    double d;              /* within distance */
} sel_node;

struct mm_atomsel {
    char *text;
    sel_node *nodes;
    size_t nnodes, cap_nodes;
    sel_value *values;
    size_t nvalues, cap_values;
    size_t root;
    int mentions;
};

static const char *const kw_flags[] = {"protein", "nucleic", "ligand", "hetatm", "backbone",
                                       "sidechain", "water", "hydrogen", NULL};
static const char *const kw_fields[] = {"chain", "resname", "name", "element", "segid", "index",
                                        "serial", "resid", NULL};
/* Aliases of the fields, as MDAnalysis (chainID) and PyMOL (resn, resi,
 * elem, segi, id) spell them; the same order as kw_fields. */
static const char *const kw_alias[] = {"chainid", "resn", "atomname", "elem", "segi", "idx", "id",
                                       "resi", NULL};

/* ------------------------------------------------------------ tokens */

typedef struct tok {
    const char *s;
    size_t len, col;       /* col: 1-based column of the first character */
} tok;

typedef struct parser {
    mm_atomsel *sel;
    tok *t;
    size_t nt, pos;
    int depth;
    mm_err *err;
} parser;

static int tokenize(const char *text, tok **out, size_t *n, mm_err *err)
{
    size_t len = strlen(text), k = 0;
    tok *t = mm_alloc_array(len + 1, sizeof *t);
    if (!t)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < len;) {
        if (isspace((unsigned char)text[i])) {
            i++;
            continue;
        }
        size_t j = i + 1;
        if (text[i] != '(' && text[i] != ')')
            while (j < len && !isspace((unsigned char)text[j]) && text[j] != '(' && text[j] != ')')
                j++;
        t[k].s = text + i;
        t[k].len = j - i;
        t[k++].col = i + 1;
        i = j;
    }
    t[k].s = text + len;
    t[k].len = 0;
    t[k].col = len + 1;
    *out = t;
    *n = k;
    return MM_OK;
}

static int tok_is(const tok *t, const char *word)
{
    return t->len == strlen(word) && !strncasecmp(t->s, word, t->len);
}

static int word_index(const tok *t, const char *const *list)
{
    for (int i = 0; list[i]; i++)
        if (tok_is(t, list[i]))
            return i;
    return -1;
}

static int field_of(const tok *t)
{
    int f = word_index(t, kw_fields);
    return f >= 0 ? f : word_index(t, kw_alias);
}

/* Words that end a list of values. */
static int reserved(const tok *t)
{
    static const char *const ops[] = {"and", "or", "not", "within", "of", "all", "none", NULL};
    return t->len == 0 || *t->s == '(' || *t->s == ')' || word_index(t, ops) >= 0
        || word_index(t, kw_flags) >= 0 || field_of(t) >= 0;
}

static int unexpected(parser *p, const char *expected)
{
    const tok *t = &p->t[p->pos];
    if (!t->len)
        return mm_err_set(p->err, MM_EPARSE, "unexpected end at column %zu (expected %s)", t->col,
                          expected);
    return mm_err_set(p->err, MM_EPARSE, "unexpected '%.*s' at column %zu (expected %s)",
                      (int)(t->len > 40 ? 40 : t->len), t->s, t->col, expected);
}

/* ------------------------------------------------------------ building */

static int add_node(parser *p, int kind, int what, size_t *out)
{
    mm_atomsel *s = p->sel;
    if (s->nnodes == s->cap_nodes) {
        size_t cap = s->cap_nodes ? 2 * s->cap_nodes : 16;
        sel_node *nn = mm_realloc_array(s->nodes, cap, sizeof *nn);
        if (!nn)
            return mm_err_set(p->err, MM_ENOMEM, "out of memory");
        s->nodes = nn;
        s->cap_nodes = cap;
    }
    sel_node *n = &s->nodes[s->nnodes];
    memset(n, 0, sizeof *n);
    n->kind = kind;
    n->what = what;
    n->first = s->nvalues;
    *out = s->nnodes++;
    return MM_OK;
}

static int add_value(parser *p, const sel_value *v)
{
    mm_atomsel *s = p->sel;
    if (s->nvalues == s->cap_values) {
        size_t cap = s->cap_values ? 2 * s->cap_values : 16;
        sel_value *nv = mm_realloc_array(s->values, cap, sizeof *nv);
        if (!nv)
            return mm_err_set(p->err, MM_ENOMEM, "out of memory");
        s->values = nv;
        s->cap_values = cap;
    }
    s->values[s->nvalues++] = *v;
    return MM_OK;
}

/* A signed number at *s (advanced past it) with an optional letter after
 * it when icode is non-NULL; 0 on success. */
static int parse_number(const char **s, long lo_bound, long *v, char *icode)
{
    char *end;
    if (!isdigit((unsigned char)**s) && !(**s == '-' && isdigit((unsigned char)(*s)[1])))
        return -1;
    errno = 0;
    long x = strtol(*s, &end, 10);
    if (errno || x < lo_bound || x > INT_MAX || x < INT_MIN)
        return -1;
    *s = end;
    if (icode) {
        *icode = ' ';
        if (isalpha((unsigned char)**s))
            *icode = *(*s)++;
    }
    *v = x;
    return 0;
}

/* N, N-M or N:M into v (with insertion codes for resid). */
static int parse_range(const tok *t, int resid, sel_value *v)
{
    char buf[64];
    if (t->len >= sizeof buf)
        return -1;
    memcpy(buf, t->s, t->len);
    buf[t->len] = '\0';
    const char *s = buf;
    long lo_bound = resid ? LONG_MIN : 0;
    if (parse_number(&s, lo_bound, &v->lo, resid ? &v->lo_ic : NULL))
        return -1;
    v->hi = v->lo;
    v->hi_ic = v->lo_ic;
    if (*s == '-' || *s == ':') {
        s++;
        if (parse_number(&s, lo_bound, &v->hi, resid ? &v->hi_ic : NULL))
            return -1;
    }
    return *s ? -1 : 0;
}

static int field_values(parser *p, int field, size_t node)
{
    static const char *const expect[] = {
        "a chain id", "a residue name", "an atom name", "an element", "a segment id",
        "an index N, N-M or N:M", "a serial N, N-M or N:M", "a residue number N, NA, N-M or N:M"};
    while (!reserved(&p->t[p->pos])) {
        const tok *t = &p->t[p->pos];
        sel_value v;
        memset(&v, 0, sizeof v);
        if ((field == S_RESID || field == S_INDEX || field == S_SERIAL)
            && parse_range(t, field == S_RESID, &v))
            return unexpected(p, expect[field]);
        if (!(v.text = mm_alloc_array(t->len + 1, 1)))
            return mm_err_set(p->err, MM_ENOMEM, "out of memory");
        memcpy(v.text, t->s, t->len);
        v.text[t->len] = '\0';
        if (add_value(p, &v)) {
            free(v.text);
            return MM_ENOMEM;
        }
        if (field == S_RESNAME && mm_mol_is_water(v.text))
            p->sel->mentions |= MM_ATOMSEL_WATER;
        if (field == S_ELEMENT && (!strcasecmp(v.text, "H") || !strcasecmp(v.text, "D")))
            p->sel->mentions |= MM_ATOMSEL_HYDROGEN;
        p->sel->nodes[node].count++;
        p->pos++;
    }
    return p->sel->nodes[node].count ? MM_OK : unexpected(p, expect[field]);
}

static int parse_or(parser *p, size_t *out);
static int parse_unary(parser *p, size_t *out);

static int parse_within(parser *p, size_t *out)
{
    const tok *t = &p->t[p->pos];
    char buf[64], *end;
    if (t->len == 0 || t->len >= sizeof buf)
        return unexpected(p, "a distance in Å");
    memcpy(buf, t->s, t->len);
    buf[t->len] = '\0';
    errno = 0;
    double d = strtod(buf, &end);
    if (end == buf || *end || errno || !isfinite(d) || d < 0 || d > MAX_WITHIN)
        return unexpected(p, "a distance in Å from 0 to 1000");
    p->pos++;
    if (!tok_is(&p->t[p->pos], "of"))
        return unexpected(p, "'of'");
    p->pos++;
    size_t child, n;
    int rc = parse_unary(p, &child);
    if (!rc && !(rc = add_node(p, N_WITHIN, 0, &n))) {
        p->sel->nodes[n].a = child;
        p->sel->nodes[n].d = d;
        *out = n;
    }
    return rc;
}

static int parse_primary(parser *p, size_t *out)
{
    const tok *t = &p->t[p->pos];
    int k;
    if (t->len == 1 && *t->s == '(') {
        p->pos++;
        int rc = parse_or(p, out);
        if (rc)
            return rc;
        if (!(p->t[p->pos].len == 1 && *p->t[p->pos].s == ')'))
            return unexpected(p, "')'");
        p->pos++;
        return MM_OK;
    }
    if (tok_is(t, "all") || tok_is(t, "none")) {
        p->pos++;
        return add_node(p, tok_is(t, "all") ? N_ALL : N_NONE, 0, out);
    }
    if ((k = word_index(t, kw_flags)) >= 0) {
        p->pos++;
        if (k == F_WATER)
            p->sel->mentions |= MM_ATOMSEL_WATER;
        if (k == F_HYDROGEN)
            p->sel->mentions |= MM_ATOMSEL_HYDROGEN;
        return add_node(p, N_FLAG, k, out);
    }
    if ((k = field_of(t)) >= 0) {
        p->pos++;
        int kind = k == S_RESID ? N_RESID : (k == S_INDEX || k == S_SERIAL) ? N_NUM : N_STR;
        int rc = add_node(p, kind, k, out);
        return rc ? rc : field_values(p, k, *out);
    }
    return unexpected(p, "a keyword such as chain, resid, name, protein, not or '('");
}

static int parse_unary(parser *p, size_t *out)
{
    if (++p->depth > MAX_DEPTH)
        return mm_err_set(p->err, MM_EPARSE, "nested deeper than %d at column %zu", MAX_DEPTH,
                          p->t[p->pos].col);
    int rc;
    if (tok_is(&p->t[p->pos], "not")) {
        size_t child;
        p->pos++;
        rc = parse_unary(p, &child);
        if (!rc && !(rc = add_node(p, N_NOT, 0, out)))
            p->sel->nodes[*out].a = child;
    } else if (tok_is(&p->t[p->pos], "within")) {
        p->pos++;
        rc = parse_within(p, out);
    } else {
        rc = parse_primary(p, out);
    }
    p->depth--;
    return rc;
}

/* A chain of operands joined by op ("and" / "or"), left-associative. */
static int parse_chain(parser *p, const char *op, int kind, int (*operand)(parser *, size_t *),
                       size_t *out)
{
    size_t left, right, n;
    int rc = operand(p, &left);
    while (!rc && tok_is(&p->t[p->pos], op)) {
        p->pos++;
        if ((rc = operand(p, &right)) || (rc = add_node(p, kind, 0, &n)))
            break;
        p->sel->nodes[n].a = left;
        p->sel->nodes[n].b = right;
        left = n;
    }
    if (!rc)
        *out = left;
    return rc;
}

static int parse_and(parser *p, size_t *out)
{
    return parse_chain(p, "and", N_AND, parse_unary, out);
}

static int parse_or(parser *p, size_t *out)
{
    if (++p->depth > MAX_DEPTH)
        return mm_err_set(p->err, MM_EPARSE, "nested deeper than %d at column %zu", MAX_DEPTH,
                          p->t[p->pos].col);
    int rc = parse_chain(p, "or", N_OR, parse_and, out);
    p->depth--;
    return rc;
}

void mm_atomsel_free(mm_atomsel *s)
{
    if (!s)
        return;
    for (size_t i = 0; i < s->nvalues; i++)
        free(s->values[i].text);
    free(s->values);
    free(s->nodes);
    free(s->text);
    free(s);
}

int mm_atomsel_compile(const char *text, mm_atomsel **out, mm_err *err)
{
    parser p;
    memset(&p, 0, sizeof p);
    p.err = err;
    mm_atomsel *s = calloc(1, sizeof *s);
    int rc = s && (s->text = strdup(text)) ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    p.sel = s;
    if (!rc)
        rc = tokenize(s->text, &p.t, &p.nt, err);
    if (!rc && p.nt == 0)
        rc = mm_err_set(err, MM_EPARSE, "empty selection (use 'all' for every atom)");
    if (!rc)
        rc = parse_or(&p, &s->root);
    if (!rc && p.pos < p.nt)
        rc = unexpected(&p, "and, or or the end");
    free(p.t);
    if (rc) {
        mm_atomsel_free(s);
        return rc;
    }
    *out = s;
    return MM_OK;
}

const char *mm_atomsel_text(const mm_atomsel *s)
{
    return s->text;
}

int mm_atomsel_mentions(const mm_atomsel *s, int what)
{
    return (s->mentions & what) != 0;
}

/* ------------------------------------------------------------ matching */

/* Shell-style match of the whole of s against pat with * and ?. */
static int glob(const char *pat, const char *s, int nocase)
{
    const char *star = NULL, *resume = NULL;
    while (*s) {
        int eq = nocase ? tolower((unsigned char)*pat) == tolower((unsigned char)*s) : *pat == *s;
        if (*pat == '?' || (*pat && *pat != '*' && eq)) {
            pat++;
            s++;
        } else if (*pat == '*') {
            star = pat++;
            resume = s;
        } else if (star) {
            pat = star + 1;
            s = ++resume;
        } else {
            return 0;
        }
    }
    while (*pat == '*')
        pat++;
    return *pat == '\0';
}

static int in_names(const char *name, const char *const *list)
{
    for (size_t i = 0; list[i]; i++)
        if (!strcmp(name, list[i]))
            return 1;
    return 0;
}

/* Amino acids: MDAnalysis' protein residue names (CHARMM, GROMACS, AMBER)
 * and the PDB's common modified residues (SEP TPO PTR SEC PYL), which
 * MDAnalysis leaves out. */
static int is_protein(const char *rn)
{
    static const char *const aa[] = {
        "ALA", "ARG", "ASN", "ASP", "CYS", "GLN", "GLU", "GLY", "HIS", "ILE", "LEU", "LYS", "MET",
        "PHE", "PRO", "SER", "THR", "TRP", "TYR", "VAL", "HSD", "HSE", "HSP", "ALAD", "MSE",
        "ARGN", "ASPH", "CYS2", "CYSH", "QLN", "PGLU", "GLUH", "HIS1", "HISD", "HISE", "HISH",
        "LYSH", "ASN1", "CYS1", "HISA", "HISB", "HIS2", "HID", "HIE", "HIP", "ORN", "DAB", "LYN",
        "HYP", "CYM", "CYX", "ASH", "GLH", "ACE", "NME", "NALA", "NGLY", "NSER", "NTHR", "NLEU",
        "NILE", "NVAL", "NASN", "NGLN", "NARG", "NHID", "NHIE", "NHIP", "NTRP", "NPHE", "NTYR",
        "NGLU", "NASP", "NLYS", "NPRO", "NCYS", "NCYX", "NMET", "CALA", "CGLY", "CSER", "CTHR",
        "CLEU", "CILE", "CVAL", "CASF", "CASN", "CGLN", "CARG", "CHID", "CHIE", "CHIP", "CTRP",
        "CPHE", "CTYR", "CGLU", "CASP", "CLYS", "CPRO", "CCYS", "CCYX", "CMET", "CME", "ASF",
        "SEP", "TPO", "PTR", "SEC", "PYL", NULL};
    return in_names(rn, aa);
}

/* Nucleotides: MDAnalysis' list plus DU and DI. */
static int is_nucleic(const char *rn)
{
    static const char *const nu[] = {
        "ADE", "URA", "CYT", "GUA", "THY", "DA", "DC", "DG", "DT", "DU", "DI", "RA", "RU", "RG",
        "RC", "A", "T", "U", "C", "G", "I", "DA5", "DC5", "DG5", "DT5", "DA3", "DC3", "DG3",
        "DT3", "RA5", "RU5", "RG5", "RC5", "RA3", "RU3", "RG3", "RC3", NULL};
    return in_names(rn, nu);
}

static int is_backbone(const mm_atom *a)
{
    static const char *const prot[] = {"N", "CA", "C", "O", NULL};
    static const char *const nucl[] = {"P", "OP1", "OP2", "O1P", "O2P", "O5'", "C5'", "C4'",
                                       "C3'", "O3'", NULL};
    return (is_protein(a->resname) && in_names(a->name, prot))
        || (is_nucleic(a->resname) && in_names(a->name, nucl));
}

/* Side chain: a protein atom that is not on the backbone, not a terminal
 * oxygen and not a backbone hydrogen. */
static int is_sidechain(const mm_atom *a)
{
    static const char *const not_side[] = {"N", "CA", "C", "O", "OXT", "OT1", "OT2", "H", "HN",
                                           "H1", "H2", "H3", "HA", "HA2", "HA3", NULL};
    return is_protein(a->resname) && !in_names(a->name, not_side);
}

static int flag_match(int flag, const mm_atom *a)
{
    switch (flag) {
    case F_PROTEIN: return is_protein(a->resname);
    case F_NUCLEIC: return is_nucleic(a->resname);
    case F_LIGAND:
        return a->hetatm && !mm_mol_is_water(a->resname) && !is_protein(a->resname)
            && !is_nucleic(a->resname);
    case F_HETATM: return a->hetatm != 0;
    case F_BACKBONE: return is_backbone(a);
    case F_SIDECHAIN: return is_sidechain(a);
    case F_WATER: return mm_mol_is_water(a->resname);
    default: return mm_element_number(a->element) == 1;
    }
}

/* (resseq, icode) ordered by number, then insertion code with none first. */
static int resid_cmp(long r1, char i1, long r2, char i2)
{
    if (r1 != r2)
        return r1 < r2 ? -1 : 1;
    int a = i1 == ' ' || !i1 ? 0 : (unsigned char)i1, b = i2 == ' ' || !i2 ? 0 : (unsigned char)i2;
    return (a > b) - (a < b);
}

static int value_match(const sel_node *n, const sel_value *v, const mm_atom *a, size_t index)
{
    switch (n->what) {
    case S_CHAIN: return glob(v->text, a->chain, 0);
    case S_RESNAME: return glob(v->text, a->resname, 0);
    case S_NAME: return glob(v->text, a->name, 0);
    case S_ELEMENT: return glob(v->text, a->element, 1);
    case S_SEGID: return glob(v->text, a->segid, 0);
    case S_INDEX: return index >= (size_t)v->lo && index <= (size_t)v->hi;
    case S_SERIAL: return a->serial >= v->lo && a->serial <= v->hi;
    default:
        return resid_cmp(a->resseq, a->icode, v->lo, v->lo_ic) >= 0
            && resid_cmp(a->resseq, a->icode, v->hi, v->hi_ic) <= 0;
    }
}

static int atom_match(const mm_atomsel *s, const sel_node *n, const mm_atom *a, size_t index)
{
    if (n->kind == N_FLAG)
        return flag_match(n->what, a);
    for (size_t i = 0; i < n->count; i++)
        if (value_match(n, &s->values[n->first + i], a, index))
            return 1;
    return 0;
}

typedef struct eval_ctx {
    const mm_atomsel *s;
    const mm_mol *m;
    size_t first, count;
    mm_err *err;
} eval_ctx;

static int eval_node(const eval_ctx *c, size_t node, unsigned char *mask);

/* Atoms within n->d of the atoms the child selects, through a k-d tree of
 * those atoms: one nearest-neighbour query per atom of the model. */
static int eval_within(const eval_ctx *c, const sel_node *n, unsigned char *mask)
{
    size_t k = 0;
    mm_kdtree *tree = NULL;
    double *xyz = mm_alloc_array(c->count ? c->count : 1, 3 * sizeof *xyz);
    int rc = xyz ? eval_node(c, n->a, mask) : mm_err_set(c->err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; !rc && i < c->count; i++)
        if (mask[i])
            memcpy(&xyz[3 * k++], c->m->atoms[c->first + i].xyz, 3 * sizeof *xyz);
    if (!rc && k)
        rc = mm_kdtree_create(k, xyz, &tree, c->err);
    double d2max = n->d * n->d;
    for (size_t i = 0; !rc && i < c->count; i++) {
        double d2;
        if (mask[i] || !tree)
            continue;
        long j = mm_kdtree_nearest(tree, c->m->atoms[c->first + i].xyz, &d2);
        mask[i] = j >= 0 && d2 <= d2max;
    }
    mm_kdtree_free(tree);
    free(xyz);
    return rc;
}

static int eval_binary(const eval_ctx *c, const sel_node *n, unsigned char *mask)
{
    unsigned char *tmp = mm_alloc_array(c->count ? c->count : 1, 1);
    if (!tmp)
        return mm_err_set(c->err, MM_ENOMEM, "out of memory");
    int rc = eval_node(c, n->a, mask);
    if (!rc)
        rc = eval_node(c, n->b, tmp);
    for (size_t i = 0; !rc && i < c->count; i++)
        mask[i] = n->kind == N_AND ? (mask[i] && tmp[i]) : (mask[i] || tmp[i]);
    free(tmp);
    return rc;
}

static int eval_node(const eval_ctx *c, size_t node, unsigned char *mask)
{
    const sel_node *n = &c->s->nodes[node];
    int rc = MM_OK;
    switch (n->kind) {
    case N_ALL:
    case N_NONE:
        memset(mask, n->kind == N_ALL, c->count);
        break;
    case N_AND:
    case N_OR:
        rc = eval_binary(c, n, mask);
        break;
    case N_NOT:
        rc = eval_node(c, n->a, mask);
        for (size_t i = 0; i < c->count; i++)
            mask[i] = !mask[i];
        break;
    case N_WITHIN:
        rc = eval_within(c, n, mask);
        break;
    default:
        for (size_t i = 0; i < c->count; i++)
            mask[i] = (unsigned char)atom_match(c->s, n, &c->m->atoms[c->first + i], i);
    }
    return rc;
}

int mm_atomsel_eval(const mm_atomsel *s, const mm_mol *m, size_t first, size_t count,
                    unsigned char *mask, mm_err *err)
{
    if (first > m->natoms || count > m->natoms - first)
        return mm_err_set(err, MM_EINVAL, "atom range %zu+%zu outside the molecule's %zu atoms",
                          first, count, m->natoms);
    eval_ctx c = {s, m, first, count, err};
    return eval_node(&c, s->root, mask);
}
