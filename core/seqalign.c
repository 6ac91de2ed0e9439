/* core/seqalign.c — Gotoh's affine-gap Needleman–Wunsch.
 *
 * Three score layers per cell (Durbin et al. notation): M ends in a match
 * column, X in a gap in B (A's residue against '-'), Y in a gap in A.  All
 * transitions between layers are allowed, so the optimum is over every
 * alignment.  Two rows of each layer are kept; one traceback byte per cell
 * records the best predecessor layer of M, X and Y (two bits each).
 * Scores are sums of integers and of the gap costs, so with the usual
 * half-integer costs the arithmetic is exact and ties are exact ties.
 */
#include "core/seqalign.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

enum { ST_M = 0, ST_X = 1, ST_Y = 2 };

static const char BLOSUM_ALPHABET[] = "ARNDCQEGHILKMFPSTWYVBZX*";
enum { BLOSUM_X = 22 };

/* NCBI BLOSUM62, rows and columns in BLOSUM_ALPHABET order. */
static const signed char BLOSUM62[24][24] = {
    { 4,-1,-2,-2, 0,-1,-1, 0,-2,-1,-1,-1,-1,-2,-1, 1, 0,-3,-2, 0,-2,-1, 0,-4},  /* A */
    {-1, 5, 0,-2,-3, 1, 0,-2, 0,-3,-2, 2,-1,-3,-2,-1,-1,-3,-2,-3,-1, 0,-1,-4},  /* R */
    {-2, 0, 6, 1,-3, 0, 0, 0, 1,-3,-3, 0,-2,-3,-2, 1, 0,-4,-2,-3, 3, 0,-1,-4},  /* N */
    {-2,-2, 1, 6,-3, 0, 2,-1,-1,-3,-4,-1,-3,-3,-1, 0,-1,-4,-3,-3, 4, 1,-1,-4},  /* D */
    { 0,-3,-3,-3, 9,-3,-4,-3,-3,-1,-1,-3,-1,-2,-3,-1,-1,-2,-2,-1,-3,-3,-2,-4},  /* C */
    {-1, 1, 0, 0,-3, 5, 2,-2, 0,-3,-2, 1, 0,-3,-1, 0,-1,-2,-1,-2, 0, 3,-1,-4},  /* Q */
    {-1, 0, 0, 2,-4, 2, 5,-2, 0,-3,-3, 1,-2,-3,-1, 0,-1,-3,-2,-2, 1, 4,-1,-4},  /* E */
    { 0,-2, 0,-1,-3,-2,-2, 6,-2,-4,-4,-2,-3,-3,-2, 0,-2,-2,-3,-3,-1,-2,-1,-4},  /* G */
    {-2, 0, 1,-1,-3, 0, 0,-2, 8,-3,-3,-1,-2,-1,-2,-1,-2,-2, 2,-3, 0, 0,-1,-4},  /* H */
    {-1,-3,-3,-3,-1,-3,-3,-4,-3, 4, 2,-3, 1, 0,-3,-2,-1,-3,-1, 3,-3,-3,-1,-4},  /* I */
    {-1,-2,-3,-4,-1,-2,-3,-4,-3, 2, 4,-2, 2, 0,-3,-2,-1,-2,-1, 1,-4,-3,-1,-4},  /* L */
    {-1, 2, 0,-1,-3, 1, 1,-2,-1,-3,-2, 5,-1,-3,-1, 0,-1,-3,-2,-2, 0, 1,-1,-4},  /* K */
    {-1,-1,-2,-3,-1, 0,-2,-3,-2, 1, 2,-1, 5, 0,-2,-1,-1,-1,-1, 1,-3,-1,-1,-4},  /* M */
    {-2,-3,-3,-3,-2,-3,-3,-3,-1, 0, 0,-3, 0, 6,-4,-2,-2, 1, 3,-1,-3,-3,-1,-4},  /* F */
    {-1,-2,-2,-1,-3,-1,-1,-2,-2,-3,-3,-1,-2,-4, 7,-1,-1,-4,-3,-2,-2,-1,-2,-4},  /* P */
    { 1,-1, 1, 0,-1, 0, 0, 0,-1,-2,-2, 0,-1,-2,-1, 4, 1,-3,-2,-2, 0, 0, 0,-4},  /* S */
    { 0,-1, 0,-1,-1,-1,-1,-2,-2,-1,-1,-1,-1,-2,-1, 1, 5,-2,-2, 0,-1,-1, 0,-4},  /* T */
    {-3,-3,-4,-4,-2,-2,-3,-2,-2,-3,-2,-3,-1, 1,-4,-3,-2,11, 2,-3,-4,-3,-2,-4},  /* W */
    {-2,-2,-2,-3,-2,-1,-2,-3, 2,-1,-1,-2,-1, 3,-3,-2,-2, 2, 7,-1,-3,-2,-1,-4},  /* Y */
    { 0,-3,-3,-3,-1,-2,-2,-3,-3, 3, 1,-2, 1,-1,-2,-2, 0,-3,-1, 4,-3,-2,-1,-4},  /* V */
    {-2,-1, 3, 4,-3, 0, 1,-1, 0,-3,-4, 0,-3,-3,-2, 0,-1,-4,-3,-3, 4, 1,-1,-4},  /* B */
    {-1, 0, 0, 1,-3, 3, 4,-2, 0,-3,-3, 1,-1,-3,-1, 0,-1,-3,-2,-2, 1, 4,-1,-4},  /* Z */
    { 0,-1,-1,-1,-2,-1,-1,-1,-1,-1,-1,-1,-1,-1,-2, 0, 0,-2,-1,-1,-1,-1,-1,-4},  /* X */
    {-4,-4,-4,-4,-4,-4,-4,-4,-4,-4,-4,-4,-4,-4,-4,-4,-4,-4,-4,-4,-4,-4,-4, 1},  /* * */
};

/* A, C, G, T (= U), N. */
static const signed char NUCLEIC[5][5] = {
    { 5, -4, -4, -4, -2},
    {-4,  5, -4, -4, -2},
    {-4, -4,  5, -4, -2},
    {-4, -4, -4,  5, -2},
    {-2, -2, -2, -2, -1},
};

/* Index of a one-letter code in the kind's alphabet, or -1 if the
 * character is not acceptable at all. */
static int code_index(char ch, int kind)
{
    int c = toupper((unsigned char)ch);
    if (kind == MM_SEQ_NUCLEIC) {
        static const char nuc[] = "ACGT";
        if (c == 'U')
            return 3;
        const char *p = isalpha(c) ? strchr(nuc, c) : NULL;
        return p ? (int)(p - nuc) : (isalpha(c) ? 4 : -1);
    }
    if (!isalpha(c) && c != '*')
        return -1;
    const char *p = strchr(BLOSUM_ALPHABET, c);
    return p ? (int)(p - BLOSUM_ALPHABET) : BLOSUM_X;
}

static int index_score(int x, int y, int kind)
{
    return kind == MM_SEQ_NUCLEIC ? NUCLEIC[x][y] : BLOSUM62[x][y];
}

int mm_seqalign_pair_score(char x, char y, int kind)
{
    int i = code_index(x, kind), j = code_index(y, kind);
    if (i < 0) i = kind == MM_SEQ_NUCLEIC ? 4 : BLOSUM_X;
    if (j < 0) j = kind == MM_SEQ_NUCLEIC ? 4 : BLOSUM_X;
    return index_score(i, j, kind);
}

void mm_seqalign_opts_default(mm_seqalign_opts *o)
{
    o->gap_open = 10.0;
    o->gap_extend = 0.5;
    o->end_gaps = 0;
    o->kind = MM_SEQ_PROTEIN;
}

typedef struct nw {
    size_t na, nb;
    unsigned char *ea, *eb;   /* alphabet indices */
    int kind, end_free;
    double go, ge;
    unsigned char *tb;        /* (na + 1) × (nb + 1) */
    double *row[6];           /* previous M X Y, current M X Y */
} nw;

/* max over (m, x, y) with the earlier layer winning ties. */
static double best3(double m, double x, double y, int *st)
{
    double v = m;
    *st = ST_M;
    if (x > v) { v = x; *st = ST_X; }
    if (y > v) { v = y; *st = ST_Y; }
    return v;
}

static void fill_row(nw *d, size_t i)
{
    const double *pm = d->row[0], *px = d->row[1], *py = d->row[2];
    double *cm = d->row[3], *cx = d->row[4], *cy = d->row[5];
    unsigned char *tb = d->tb + i * (d->nb + 1);
    int yfree = d->end_free && (i == 0 || i == d->na);
    double yo = yfree ? 0.0 : d->go, ye = yfree ? 0.0 : d->ge;
    for (size_t j = 0; j <= d->nb; j++) {
        int sm = ST_M, sx = ST_M, sy = ST_M;
        if (i > 0 && j > 0)
            cm[j] = best3(pm[j - 1], px[j - 1], py[j - 1], &sm) +
                    index_score(d->ea[i - 1], d->eb[j - 1], d->kind);
        else
            cm[j] = (i == 0 && j == 0) ? 0.0 : -INFINITY;
        if (i > 0) {
            int xfree = d->end_free && (j == 0 || j == d->nb);
            double xo = xfree ? 0.0 : d->go, xe = xfree ? 0.0 : d->ge;
            cx[j] = best3(pm[j] - xo, px[j] - xe, py[j] - xo, &sx);
        } else {
            cx[j] = -INFINITY;
        }
        if (j > 0)
            cy[j] = best3(cm[j - 1] - yo, cx[j - 1] - yo, cy[j - 1] - ye, &sy);
        else
            cy[j] = -INFINITY;
        tb[j] = (unsigned char)(sm | sx << 2 | sy << 4);
    }
}

static double fill(nw *d)
{
    for (size_t i = 0; i <= d->na; i++) {
        fill_row(d, i);
        for (int k = 0; k < 3; k++) {
            double *t = d->row[k];
            d->row[k] = d->row[k + 3];
            d->row[k + 3] = t;
        }
    }
    int st;
    size_t nb = d->nb;
    double s = best3(d->row[0][nb], d->row[1][nb], d->row[2][nb], &st);
    d->tb[0] = (unsigned char)st;  /* cell (0,0) has no predecessor: reuse */
    return s;
}

/* Walks back from (na, nb) in the final state (stashed in tb[0] by fill)
 * and records the match columns. */
static void traceback(const nw *d, mm_seqalign *al)
{
    size_t i = d->na, j = d->nb, w = d->nb + 1;
    int st = d->tb[0] & 3;
    for (size_t k = 0; k < d->na; k++)
        al->a_to_b[k] = -1;
    for (size_t k = 0; k < d->nb; k++)
        al->b_to_a[k] = -1;
    while (i > 0 || j > 0) {
        unsigned char t = d->tb[i * w + j];
        if (st == ST_M) {
            al->a_to_b[i - 1] = (long)(j - 1);
            al->b_to_a[j - 1] = (long)(i - 1);
            st = t & 3;
            i--;
            j--;
        } else if (st == ST_X) {
            st = (t >> 2) & 3;
            i--;
        } else {
            st = (t >> 4) & 3;
            j--;
        }
    }
}

static int encode(const char *s, int kind, unsigned char *out, char which,
                  mm_err *err)
{
    for (size_t i = 0; s[i]; i++) {
        int c = code_index(s[i], kind);
        if (c < 0)
            return mm_err_set(err, MM_EINVAL,
                              "seqalign: sequence %c position %zu: "
                              "character 0x%02x is not a residue code",
                              which, i + 1, (unsigned char)s[i]);
        out[i] = (unsigned char)c;
    }
    return MM_OK;
}

static void summarise(const char *a, const char *b, mm_seqalign *al)
{
    al->n_aligned = al->n_identical = 0;
    for (size_t i = 0; i < al->na; i++) {
        if (al->a_to_b[i] < 0)
            continue;
        al->n_aligned++;
        al->n_identical += toupper((unsigned char)a[i]) ==
                           toupper((unsigned char)b[al->a_to_b[i]]);
    }
    size_t mn = al->na < al->nb ? al->na : al->nb;
    al->identity = al->n_aligned ? (double)al->n_identical / (double)al->n_aligned : 0.0;
    al->coverage = mn ? (double)al->n_aligned / (double)mn : 0.0;
}

static int check_opts(const char *a, const char *b, const mm_seqalign_opts *o,
                      mm_err *err)
{
    if (!a || !b)
        return mm_err_set(err, MM_EINVAL, "seqalign: NULL sequence");
    if (!(o->gap_open >= 0.0) || !(o->gap_extend >= 0.0) ||
        !isfinite(o->gap_open) || !isfinite(o->gap_extend))
        return mm_err_set(err, MM_EINVAL,
                          "seqalign: gap costs must be finite and >= 0");
    if (o->kind != MM_SEQ_PROTEIN && o->kind != MM_SEQ_NUCLEIC)
        return mm_err_set(err, MM_EINVAL, "seqalign: unknown kind %d", o->kind);
    size_t na = strlen(a), nb = strlen(b);
    if ((double)(na + 1) * (double)(nb + 1) > 1073741824.0)
        return mm_err_set(err, MM_EINVAL,
                          "seqalign: %zu x %zu residues is too large", na, nb);
    return MM_OK;
}

static void nw_free(nw *d)
{
    free(d->ea);
    free(d->eb);
    free(d->tb);
    for (int k = 0; k < 6; k++)
        free(d->row[k]);
}

int mm_seqalign_global(const char *a, const char *b,
                       const mm_seqalign_opts *opts, mm_seqalign **out,
                       mm_err *err)
{
    mm_seqalign_opts o;
    if (opts) o = *opts; else mm_seqalign_opts_default(&o);
    int rc = check_opts(a, b, &o, err);
    if (rc != MM_OK)
        return rc;
    if (!out)
        return mm_err_set(err, MM_EINVAL, "seqalign: NULL result");
    nw d = {.na = strlen(a), .nb = strlen(b), .kind = o.kind,
            .end_free = !o.end_gaps, .go = o.gap_open, .ge = o.gap_extend};
    mm_seqalign *al = calloc(1, sizeof *al);
    d.ea = mm_alloc_array(d.na + 1, 1);
    d.eb = mm_alloc_array(d.nb + 1, 1);
    d.tb = mm_alloc_array(mm_size_mul(d.na + 1, d.nb + 1), 1);
    int ok = al && d.ea && d.eb && d.tb;
    for (int k = 0; k < 6; k++)
        ok = ok && (d.row[k] = mm_alloc_array(d.nb + 1, sizeof(double))) != NULL;
    if (ok) {
        al->a_to_b = mm_alloc_array(d.na + 1, sizeof *al->a_to_b);
        al->b_to_a = mm_alloc_array(d.nb + 1, sizeof *al->b_to_a);
        ok = al->a_to_b && al->b_to_a;
    }
    if (!ok) {
        rc = mm_err_set(err, MM_ENOMEM, "seqalign: out of memory");
        goto fail;
    }
    if ((rc = encode(a, o.kind, d.ea, 'A', err)) != MM_OK ||
        (rc = encode(b, o.kind, d.eb, 'B', err)) != MM_OK)
        goto fail;
    al->na = d.na;
    al->nb = d.nb;
    al->score = fill(&d);
    traceback(&d, al);
    summarise(a, b, al);
    nw_free(&d);
    *out = al;
    return MM_OK;
fail:
    nw_free(&d);
    mm_seqalign_free(al);
    return rc;
}

void mm_seqalign_free(mm_seqalign *al)
{
    if (!al)
        return;
    free(al->a_to_b);
    free(al->b_to_a);
    free(al);
}

/* ---- residue names ---- */

typedef struct res_code {
    const char *name;
    char code;
} res_code;

static const res_code AMINO[] = {
    {"ALA", 'A'}, {"ARG", 'R'}, {"ASN", 'N'}, {"ASP", 'D'}, {"CYS", 'C'},
    {"GLN", 'Q'}, {"GLU", 'E'}, {"GLY", 'G'}, {"HIS", 'H'}, {"ILE", 'I'},
    {"LEU", 'L'}, {"LYS", 'K'}, {"MET", 'M'}, {"PHE", 'F'}, {"PRO", 'P'},
    {"SER", 'S'}, {"THR", 'T'}, {"TRP", 'W'}, {"TYR", 'Y'}, {"VAL", 'V'},
    {"MSE", 'M'}, {"SEP", 'S'}, {"TPO", 'T'}, {"PTR", 'Y'},
    {"HID", 'H'}, {"HIE", 'H'}, {"HIP", 'H'}, {"HSD", 'H'}, {"HSE", 'H'},
    {"HSP", 'H'}, {"CYX", 'C'}, {"CYM", 'C'}, {"ASH", 'D'}, {"GLH", 'E'},
    {"LYN", 'K'}, {"ASX", 'B'}, {"GLX", 'Z'},
};

static const res_code NUCLEOTIDE[] = {
    {"A", 'A'}, {"C", 'C'}, {"G", 'G'}, {"U", 'U'}, {"T", 'T'},
    {"DA", 'A'}, {"DC", 'C'}, {"DG", 'G'}, {"DT", 'T'}, {"DU", 'U'},
    {"RA", 'A'}, {"RC", 'C'}, {"RG", 'G'}, {"RU", 'U'},
    {"ADE", 'A'}, {"CYT", 'C'}, {"GUA", 'G'}, {"THY", 'T'}, {"URA", 'U'},
};

/* Upper-cased name without blanks into buf (size 8); 0 if it does not fit. */
static int normalise(const char *name, char buf[8])
{
    size_t n = 0;
    for (; name && *name; name++) {
        if (isspace((unsigned char)*name))
            continue;
        if (n == 7)
            return 0;
        buf[n++] = (char)toupper((unsigned char)*name);
    }
    buf[n] = '\0';
    return n > 0;
}

static char lookup(const res_code *t, size_t n, const char *name)
{
    for (size_t i = 0; i < n; i++)
        if (strcmp(t[i].name, name) == 0)
            return t[i].code;
    return 0;
}

char mm_seqalign_residue_code(const char *resname)
{
    char buf[8];
    if (!normalise(resname, buf))
        return 'X';
    char c = lookup(AMINO, sizeof AMINO / sizeof *AMINO, buf);
    return c ? c : 'X';
}

char mm_seqalign_nucleotide_code(const char *resname)
{
    char buf[8];
    if (!normalise(resname, buf))
        return 0;
    size_t nn = sizeof NUCLEOTIDE / sizeof *NUCLEOTIDE;
    char c = lookup(NUCLEOTIDE, nn, buf);
    size_t len = strlen(buf);
    if (!c && len > 1 && (buf[len - 1] == '5' || buf[len - 1] == '3')) {
        buf[len - 1] = '\0';
        c = lookup(NUCLEOTIDE, nn, buf);
    }
    return c;
}
