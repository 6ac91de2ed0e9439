#include "formats/pdb.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/elements.h"

/* Copies columns [first, last] (1-based, inclusive) of line into out,
 * blank-padded past the end of the line; returns out.  The input line is
 * never modified. */
static char *column(const char *line, size_t len, size_t first, size_t last, char *out)
{
    size_t k = 0;
    for (size_t c = first; c <= last; c++)
        out[k++] = c <= len ? line[c - 1] : ' ';
    out[k] = '\0';
    return out;
}

/* Trims blanks on both sides, in place (of our own copy). */
static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n && (s[n - 1] == ' ' || s[n - 1] == '\t'))
        s[--n] = '\0';
    return s;
}

static int is_blank(const char *s)
{
    for (; *s; s++)
        if (*s != ' ' && *s != '\t')
            return 0;
    return 1;
}

/* Powers of ten that doubles hold exactly. */
static const double pow10_exact[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10,
                                     1e11, 1e12, 1e13, 1e14, 1e15};

/* The common "[-]ddd.ddd" field: an integer mantissa below 2^53 divided by
 * an exact power of ten is one correctly rounded operation, so the result
 * is the double strtod would return (Clinger's fast path), at a fraction of
 * its cost.  Returns -1 for anything else, which then goes to strtod. */
static int parse_plain_decimal(const char *s, double *v)
{
    int neg = 0, digits = 0, frac = -1;
    long long mant = 0;
    if (*s == '-' || *s == '+')
        neg = *s++ == '-';
    for (; *s; s++) {
        if (*s >= '0' && *s <= '9') {
            if (++digits > 15)
                return -1;
            mant = mant * 10 + (*s - '0');
            if (frac >= 0)
                frac++;
        } else if (*s == '.' && frac < 0) {
            frac = 0;
        } else {
            break;
        }
    }
    while (*s == ' ')
        s++;
    if (*s || digits == 0)
        return -1;
    double d = (double)mant / pow10_exact[frac > 0 ? frac : 0];
    *v = neg ? -d : d;
    return 0;
}

/* Parses a real number filling a whole field; 0 on success. */
static int parse_real(const char *field, double *v)
{
    char *end;
    while (*field == ' ')
        field++;
    if (!*field)
        return -1;
    if (parse_plain_decimal(field, v) == 0)
        return 0;
    errno = 0;
    double d = strtod(field, &end);
    if (end == field || errno == ERANGE || !isfinite(d))
        return -1;
    while (*end == ' ')
        end++;
    if (*end)
        return -1;
    *v = d;
    return 0;
}

/* Copies columns [first, last] into out without surrounding blanks. */
static void column_trim(const char *line, size_t len, size_t first, size_t last, char *out)
{
    size_t k = 0;
    while (first <= last && first <= len && line[first - 1] == ' ')
        first++;
    while (last >= first && (last > len || line[last - 1] == ' '))
        last--;
    for (size_t c = first; c <= last; c++)
        out[k++] = line[c - 1];
    out[k] = '\0';
}

/* Parses columns [first, last] of line as a real, in place: the plain
 * decimal fast path first, strtod on a copy for anything else.  Returns 0,
 * 1 when the field is blank, -1 when it is not a finite number. */
static int field_real(const char *line, size_t len, size_t first, size_t last, double *v)
{
    char f[32];
    size_t end = last < len ? last : len;
    size_t i = first - 1;
    while (i < end && line[i] == ' ')
        i++;
    if (i >= end)
        return 1;
    int neg = 0, digits = 0, frac = -1;
    long long mant = 0;
    size_t j = i;
    if (line[j] == '-' || line[j] == '+')
        neg = line[j++] == '-';
    for (; j < end; j++) {
        char c = line[j];
        if (c >= '0' && c <= '9' && digits < 15) {
            digits++;
            mant = mant * 10 + (c - '0');
            frac += frac >= 0;
        } else if (c == '.' && frac < 0) {
            frac = 0;
        } else {
            break;
        }
    }
    if (j == end && digits > 0) {
        double d = (double)mant / pow10_exact[frac > 0 ? frac : 0];
        *v = neg ? -d : d;
        return 0;
    }
    return parse_real(column(line, len, first, last, f), v);
}

static long base36(const char *s, int upper, int *ok)
{
    long v = 0;
    *ok = 1;
    for (; *s; s++) {
        int c = (unsigned char)*s, d;
        if (isdigit(c))
            d = c - '0';
        else if (upper && c >= 'A' && c <= 'Z')
            d = c - 'A' + 10;
        else if (!upper && c >= 'a' && c <= 'z')
            d = c - 'a' + 10;
        else {
            *ok = 0;
            return 0;
        }
        v = v * 36 + d;
    }
    return v;
}

/* The plain decimal case of a hybrid-36 field ("  123", "-12"); -1 when
 * the field is anything else. */
static int decimal_field(const char *field, size_t width, int *v)
{
    size_t i = 0;
    while (i < width && field[i] == ' ')
        i++;
    int neg = i < width && field[i] == '-';
    i += neg;
    long d = 0;
    size_t digits = 0;
    for (; i < width && field[i] >= '0' && field[i] <= '9'; i++, digits++)
        d = d * 10 + (field[i] - '0');
    while (i < width && field[i] == ' ')
        i++;
    if (digits == 0 || i != width)
        return -1;
    *v = (int)(neg ? -d : d);
    return 0;
}

int mm_pdb_hy36_decode(const char *field, size_t width, int *v)
{
    char buf[16];
    if (width <= 8 && strnlen(field, width) == width && decimal_field(field, width, v) == 0)
        return 0;
    if (width == 0 || width > 8)
        return -1;
    size_t n = 0;
    while (n < width && field[n]) {
        buf[n] = field[n];
        n++;
    }
    buf[n] = '\0';
    char *s = trim(buf);
    if (!*s)
        return -1;
    long p36 = 1, p10 = 1;
    for (size_t i = 1; i < width; i++)
        p36 *= 36;
    for (size_t i = 0; i < width; i++)
        p10 *= 10;
    int ok;
    if (isupper((unsigned char)s[0]) && strlen(s) == width) {
        long d = base36(s, 1, &ok);
        if (!ok)
            return -1;
        *v = (int)(d - 10 * p36 + p10);
        return 0;
    }
    if (islower((unsigned char)s[0]) && strlen(s) == width) {
        long d = base36(s, 0, &ok);
        if (!ok)
            return -1;
        *v = (int)(d + 16 * p36 + p10);
        return 0;
    }
    char *end;
    errno = 0;
    long d = strtol(s, &end, 10);
    if (end == s || *end || errno)
        return -1;
    *v = (int)d;
    return 0;
}

int mm_pdb_hy36_encode(int v, size_t width, char *out)
{
    long p36 = 1, p10 = 1;
    for (size_t i = 1; i < width; i++)
        p36 *= 36;
    for (size_t i = 0; i < width; i++)
        p10 *= 10;
    if (v > -p10 / 10 && v < p10) {
        snprintf(out, width + 1, "%*d", (int)width, v);
        return 0;
    }
    if (v < 0 || v >= p10 + 52 * p36)
        return -1;
    long d = v - p10;
    const char *digits = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ";
    if (d < 26 * p36) {
        d += 10 * p36;
    } else {
        d -= 16 * p36;
        digits = "0123456789abcdefghijklmnopqrstuvwxyz";
    }
    out[width] = '\0';
    for (size_t i = width; i-- > 0;) {
        out[i] = digits[d % 36];
        d /= 36;
    }
    return 0;
}

/* Two-letter element symbols that appear as atom names starting in column
 * 13 of hetero groups (ions and halogens). */
static int two_letter_candidate(const char *sym2, const char *name, const char *resname)
{
    if (mm_element_number(sym2) == 0 || !isalpha((unsigned char)sym2[1]))
        return 0;
    size_t n = strlen(name);
    if (n == 2 || strcmp(name, resname) == 0)
        return 1;
    /* CL1, BR2 ...: a halogen followed by digits. */
    int halogen = (toupper((unsigned char)sym2[0]) == 'C' && toupper((unsigned char)sym2[1]) == 'L')
               || (toupper((unsigned char)sym2[0]) == 'B' && toupper((unsigned char)sym2[1]) == 'R');
    return halogen && isdigit((unsigned char)name[2]);
}

void mm_pdb_infer_element(const char *name_raw, const char *resname, char out[3])
{
    char raw[5], nm[5];
    snprintf(raw, sizeof raw, "%-4.4s", name_raw);
    snprintf(nm, sizeof nm, "%s", raw);
    char *name = trim(nm);
    strcpy(out, "X");
    if (!*name)
        return;
    /* Column 13 blank or a digit: the element is the single letter in 14. */
    if (raw[0] == ' ' || isdigit((unsigned char)raw[0])) {
        char one[2] = {raw[1], '\0'};
        if (mm_element_number(one))
            strcpy(out, mm_element_symbol(mm_element_number(one)));
        return;
    }
    /* Name starts in column 13.  For polymer residues and water this is the
     * CHARMM/AMBER habit of left-justified names (CA is C-alpha, HT1 is H);
     * elsewhere a two-letter symbol (FE, CL1, MG) is meant. */
    char sym2[3] = {raw[0], raw[1], '\0'};
    if (!mm_mol_is_polymer_residue(resname) && !mm_mol_is_water(resname)
        && two_letter_candidate(sym2, name, resname)) {
        strcpy(out, mm_element_symbol(mm_element_number(sym2)));
        return;
    }
    char one[2] = {raw[0], '\0'};
    if (mm_element_number(one))
        strcpy(out, mm_element_symbol(mm_element_number(one)));
}

/* The state of one read: the molecule being filled and what the next atom
 * record needs from the records before it. */
typedef struct reader {
    mm_lines *lines;
    mm_mol *mol;
    int last_serial;
    int after_endmdl;
} reader;

static int fail_at(reader *rd, int code, const char *what, mm_err *err)
{
    return mm_err_set(err, code, "%s:%zu: %s", mm_lines_name(rd->lines),
                      mm_lines_number(rd->lines), what);
}

static int parse_coords(reader *rd, const char *line, size_t len, mm_atom *a, mm_err *err)
{
    static const char *const axis[] = {"x", "y", "z"};
    char f[16], msg[96];
    for (int k = 0; k < 3; k++) {
        if (field_real(line, len, 31 + 8 * (size_t)k, 38 + 8 * (size_t)k, &a->xyz[k])) {
            column(line, len, 31 + 8 * (size_t)k, 38 + 8 * (size_t)k, f);
            snprintf(msg, sizeof msg, "%s coordinate '%s' is not a finite number", axis[k], trim(f));
            return fail_at(rd, MM_EPARSE, msg, err);
        }
    }
    return MM_OK;
}

/* Occupancy, B-factor and charge are optional: blank means the default. */
static int parse_extras(reader *rd, const char *line, size_t len, mm_atom *a, mm_err *err)
{
    char f[16];
    a->occupancy = 1.0;
    if (field_real(line, len, 55, 60, &a->occupancy) < 0)
        return fail_at(rd, MM_EPARSE, "occupancy (columns 55-60) is not a number", err);
    if (field_real(line, len, 61, 66, &a->bfactor) < 0)
        return fail_at(rd, MM_EPARSE, "B-factor (columns 61-66) is not a number", err);
    column(line, len, 79, 80, f);
    if (isdigit((unsigned char)f[0]) && (f[1] == '+' || f[1] == '-'))
        a->charge = (signed char)((f[1] == '-' ? -1 : 1) * (f[0] - '0'));
    return MM_OK;
}

static void parse_names(const char *line, size_t len, mm_atom *a)
{
    column(line, len, 13, 16, a->name_raw);
    column_trim(line, len, 13, 16, a->name);
    a->altloc = len >= 17 ? line[16] : ' ';
    column_trim(line, len, 18, 21, a->resname);
    a->chain[0] = len >= 22 && line[21] != ' ' ? line[21] : '\0';
    a->chain[1] = '\0';
    column_trim(line, len, 73, 76, a->segid);
}

/* Residue number: hybrid-36 in columns 23-26, or a plain 5-digit number
 * spilling into column 27 (CHARMM), in which case there is no icode. */
static int parse_resseq(reader *rd, const char *line, size_t len, mm_atom *a, mm_err *err)
{
    char f[16];
    char c27 = len >= 27 ? line[26] : ' ';
    if (isdigit((unsigned char)c27)) {
        column(line, len, 23, 27, f);
        if (mm_pdb_hy36_decode(f, 5, &a->resseq) == 0) {
            a->icode = ' ';
            return MM_OK;
        }
    }
    a->icode = c27;
    column(line, len, 23, 26, f);
    if (is_blank(f)) {
        a->resseq = 0;
        return MM_OK;
    }
    if (mm_pdb_hy36_decode(f, 4, &a->resseq))
        return fail_at(rd, MM_EPARSE, "residue number (columns 23-26) is not a number", err);
    return MM_OK;
}

static void parse_element(const char *line, size_t len, mm_atom *a)
{
    char f[8];
    char *e = trim(column(line, len, 77, 78, f));
    int z = mm_element_number(e);
    if (z && !isdigit((unsigned char)e[0])) {
        strcpy(a->element, mm_element_symbol(z));
        return;
    }
    mm_pdb_infer_element(a->name_raw, a->resname, a->element);
    a->element_inferred = 1;
}

static int parse_atom(reader *rd, const char *line, size_t len, mm_err *err)
{
    mm_atom a;
    char f[16];
    memset(&a, 0, sizeof a);
    if (len < 54)
        return fail_at(rd, MM_EPARSE, "ATOM/HETATM record is truncated (needs columns 1-54)", err);
    a.hetatm = line[0] == 'H';
    a.line = mm_lines_number(rd->lines);
    if (mm_pdb_hy36_decode(column(line, len, 7, 11, f), 5, &a.serial))
        a.serial = rd->last_serial + 1;   /* "*****" overflow markers */
    rd->last_serial = a.serial;
    parse_names(line, len, &a);
    int rc = parse_resseq(rd, line, len, &a, err);
    if (!rc)
        rc = parse_coords(rd, line, len, &a, err);
    if (!rc)
        rc = parse_extras(rd, line, len, &a, err);
    if (rc)
        return rc;
    parse_element(line, len, &a);
    if (rd->after_endmdl) {
        int next = rd->mol->models[rd->mol->nmodels - 1].number + 1;
        if (mm_mol_add_model(rd->mol, next, err))
            return MM_ENOMEM;
        rd->after_endmdl = 0;
    }
    return mm_mol_add_atom(rd->mol, &a, err);
}

static int parse_model(reader *rd, const char *line, size_t len, mm_err *err)
{
    mm_mol *m = rd->mol;
    char buf[32];
    int number = (int)m->nmodels + 1;
    snprintf(buf, sizeof buf, "%.*s", len > 6 ? (int)(len - 6 < 20 ? len - 6 : 20) : 0,
             len > 6 ? line + 6 : "");
    char *s = trim(buf), *end;
    long v = strtol(s, &end, 10);
    if (end != s && *end == '\0')
        number = (int)v;
    rd->after_endmdl = 0;
    if (m->nmodels && m->models[m->nmodels - 1].count == 0) {
        m->models[m->nmodels - 1].number = number;
        return MM_OK;
    }
    return mm_mol_add_model(m, number, err);
}

static void parse_cryst1(reader *rd, const char *line, size_t len)
{
    static const size_t cols[6][2] = {{7, 15}, {16, 24}, {25, 33}, {34, 40}, {41, 47}, {48, 54}};
    double c[6];
    char f[16];
    if (rd->mol->has_cell)
        return;
    for (int k = 0; k < 6; k++)
        if (parse_real(column(line, len, cols[k][0], cols[k][1], f), &c[k]))
            return;
    memcpy(rd->mol->cell, c, sizeof c);
    rd->mol->has_cell = 1;
}

static int parse_conect(reader *rd, const char *line, size_t len, mm_err *err)
{
    char f[8];
    int from, to;
    if (mm_pdb_hy36_decode(column(line, len, 7, 11, f), 5, &from))
        return MM_OK;
    for (size_t c = 12; c + 4 <= 31 && c <= len; c += 5) {
        if (mm_pdb_hy36_decode(column(line, len, c, c + 4, f), 5, &to))
            continue;
        if (mm_mol_add_conect(rd->mol, from, to, err))
            return MM_ENOMEM;
    }
    return MM_OK;
}

static int is_blank_tail(const char *line, size_t len, size_t from)
{
    for (size_t i = from; i < len; i++)
        if (line[i] != ' ' && line[i] != '\t')
            return 0;
    return 1;
}

static int starts(const char *line, size_t len, const char *rec)
{
    size_t n = strlen(rec);
    return len >= n && memcmp(line, rec, n) == 0;
}

static int parse_title(reader *rd, const char *line, size_t len)
{
    char f[96];
    if (rd->mol->title)
        return MM_OK;
    char *t = trim(column(line, len, 11, len < 80 ? (len > 11 ? len : 11) : 80, f));
    if (*t)
        rd->mol->title = strdup(t);
    return rd->mol->title || !*t ? MM_OK : MM_ENOMEM;
}

static int parse_line(reader *rd, const char *line, size_t len, int *done, mm_err *err)
{
    if (starts(line, len, "ATOM  ") || starts(line, len, "HETATM")
        || (len >= 4 && len < 6 && starts(line, len, "ATOM")))
        return parse_atom(rd, line, len, err);
    if (starts(line, len, "MODEL"))
        return parse_model(rd, line, len, err);
    if (starts(line, len, "ENDMDL")) {
        rd->after_endmdl = rd->mol->nmodels > 0;
        return MM_OK;
    }
    if (starts(line, len, "CRYST1"))
        parse_cryst1(rd, line, len);
    else if (starts(line, len, "CONECT"))
        return parse_conect(rd, line, len, err);
    else if (starts(line, len, "TITLE ") || starts(line, len, "HEADER"))
        return parse_title(rd, line, len) ? mm_err_set(err, MM_ENOMEM, "out of memory") : MM_OK;
    else if (starts(line, len, "END") && is_blank_tail(line, len, 3))
        *done = 1;
    return MM_OK;
}

int mm_pdb_read_lines(mm_lines *r, mm_mol **out, mm_err *err)
{
    reader rd = {r, NULL, 0, 0};
    const char *line;
    size_t len;
    int rc, done = 0;
    if ((rc = mm_mol_create(mm_lines_name(r), "pdb", &rd.mol, err)))
        return rc;
    while (!done && (rc = mm_lines_next(r, &line, &len, err)) == MM_OK)
        if ((rc = parse_line(&rd, line, len, &done, err)))
            goto fail;
    if (rc != MM_OK && rc != MM_EEMPTY)
        goto fail;
    if (rd.mol->natoms == 0) {
        rc = mm_err_set(err, MM_EEMPTY, "%s: no ATOM or HETATM records", mm_lines_name(r));
        goto fail;
    }
    while (rd.mol->nmodels > 1 && rd.mol->models[rd.mol->nmodels - 1].count == 0)
        rd.mol->nmodels--;
    *out = rd.mol;
    return MM_OK;
fail:
    mm_mol_free(rd.mol);
    return rc;
}

/* One ATOM/HETATM record in the fixed columns of the PDB format, through
 * fprintf: the reference layout, used for values the fast path below does
 * not take (non-finite or huge numbers, out-of-range serials). */
static int write_atom_printf(FILE *f, const mm_atom *a, int serial, const double *xyz,
                             double bfactor, mm_err *err)
{
    char ser[8], res[8], name[8];
    if (mm_pdb_hy36_encode(serial, 5, ser))
        return mm_err_set(err, MM_EINVAL, "atom serial %d does not fit hybrid-36", serial);
    if (mm_pdb_hy36_encode(a->resseq, 4, res))
        snprintf(res, sizeof res, "%4d", a->resseq % 10000);
    if (a->name_raw[0])
        snprintf(name, sizeof name, "%-4.4s", a->name_raw);
    else if (strlen(a->name) < 4 && strlen(a->element) == 1)
        snprintf(name, sizeof name, " %-3.3s", a->name);
    else
        snprintf(name, sizeof name, "%-4.4s", a->name);
    char charge[3] = "  ";
    if (a->charge)
        snprintf(charge, sizeof charge, "%d%c", abs(a->charge) % 10, a->charge < 0 ? '-' : '+');
    fprintf(f, "%-6s%5s %4s%c%-4.4s%c%4s%c   %8.3f%8.3f%8.3f%6.2f%6.2f      %-4.4s%2s%2s\n",
            a->hetatm ? "HETATM" : "ATOM", ser, name, a->altloc ? a->altloc : ' ',
            a->resname, a->chain[0] ? a->chain[0] : ' ', res, a->icode ? a->icode : ' ',
            xyz[0], xyz[1], xyz[2], a->occupancy, bfactor, a->segid, a->element, charge);
    return MM_OK;
}

/* The fast path formats the same record by hand into a line buffer (printf
 * was most of the time of writing a morph).  Each helper writes at p and
 * returns the end: put_left is %-w.ws, put_right %ws, put_int %wd. */
static char *put_left(char *p, const char *s, size_t w)
{
    size_t k = 0;
    for (; k < w && s[k]; k++)
        p[k] = s[k];
    for (; k < w; k++)
        p[k] = ' ';
    return p + w;
}

static char *put_right(char *p, const char *s, size_t n, size_t w)
{
    for (; n < w; w--)
        *p++ = ' ';
    memcpy(p, s, n);
    return p + n;
}

static char *put_int(char *p, long v, size_t w)
{
    char d[24];
    size_t n = 0;
    unsigned long u = v < 0 ? 0UL - (unsigned long)v : (unsigned long)v;
    do
        d[sizeof d - 1 - n++] = (char)('0' + u % 10);
    while (u /= 10);
    if (v < 0)
        d[sizeof d - 1 - n++] = '-';
    return put_right(p, d + sizeof d - n, n, w);
}

/* %w.df for |v| < 1e6 and prec <= 3.  printf rounds the exact binary value
 * to nearest (ties to even); v * 10^prec is within 1e-7 of that exact value
 * here, so rounding it agrees unless its fraction is within 1e-6 of one
 * half, and those rare near-ties go to snprintf. */
static char *put_fixed(char *p, double v, int prec, size_t w)
{
    static const double scale[4] = {1, 10, 100, 1000};
    char d[32];
    double s = fabs(v) * scale[prec], fl = floor(s);
    if (fabs(s - fl - 0.5) < 1e-6) {
        int n = snprintf(d, sizeof d, "%*.*f", (int)w, prec, v);
        memcpy(p, d, (size_t)n);
        return p + n;
    }
    unsigned long u = (unsigned long)fl + (s - fl > 0.5);
    size_t n = 0;
    for (int k = 0; k < prec; k++, u /= 10)
        d[sizeof d - 1 - n++] = (char)('0' + u % 10);
    d[sizeof d - 1 - n++] = '.';
    do
        d[sizeof d - 1 - n++] = (char)('0' + u % 10);
    while (u /= 10);
    if (signbit(v))
        d[sizeof d - 1 - n++] = '-';
    return put_right(p, d + sizeof d - n, n, w);
}

static int fast_numbers(const mm_atom *a, int serial, const double *xyz, double bfactor)
{
    double v[5] = {xyz[0], xyz[1], xyz[2], a->occupancy, bfactor};
    for (int k = 0; k < 5; k++)
        if (!(fabs(v[k]) < 1e6))
            return 0;
    return serial > -10000 && serial < 100000;
}

/* 1 when v printed as %.<prec>f takes at most w characters (so the columns
 * after it stay where the format puts them).  Values safely inside
 * (lo, hi) need no printing; near the ends the rounding decides. */
static int fits(double v, int prec, int w, double lo, double hi)
{
    char d[64];
    if (v > lo && v < hi)
        return 1;
    return isfinite(v) && fabs(v) < 1e9 && snprintf(d, sizeof d, "%.*f", prec, v) <= w;
}

/* A number wider than its fixed field would shift every later column, and
 * every reader (ours included) would read the record wrong: refuse it. */
static int check_fields(const mm_atom *a, int serial, const double *xyz, double bfactor,
                        mm_err *err)
{
    static const char axis[3] = {'x', 'y', 'z'};
    if (strlen(a->chain) > 1 || strlen(a->resname) > 4)
        return mm_err_set(err, MM_EINVAL, "atom %d (%s %s %d chain %s): a %s does not fit "
                          "the PDB format (%s); write mmCIF (-o NAME.cif) instead", serial,
                          a->name, a->resname, a->resseq, a->chain,
                          strlen(a->chain) > 1 ? "chain id of more than 1 character"
                                               : "residue name of more than 4 characters",
                          strlen(a->chain) > 1 ? "column 22" : "columns 18-21");
    for (int d = 0; d < 3; d++)
        if (!fits(xyz[d], 3, 8, -999.999, 9999.999))
            return mm_err_set(err, MM_EINVAL, "atom %d (%s %s %d%s%s): %c = %.3f does not fit the "
                              "PDB coordinate field (-999.999 to 9999.999 Å); write XYZ instead",
                              serial, a->name, a->resname, a->resseq, a->chain[0] ? " chain " : "",
                              a->chain, axis[d], xyz[d]);
    if (!fits(a->occupancy, 2, 6, -99.99, 999.99) || !fits(bfactor, 2, 6, -99.99, 999.99))
        return mm_err_set(err, MM_EINVAL, "atom %d (%s %s %d): occupancy %.2f or B-factor %.2f "
                          "does not fit its PDB field (-99.99 to 999.99)", serial, a->name,
                          a->resname, a->resseq, a->occupancy, bfactor);
    return MM_OK;
}

static int write_atom(FILE *f, const mm_atom *a, int serial, const double *xyz, double bfactor,
                      mm_err *err)
{
    if (check_fields(a, serial, xyz, bfactor, err))
        return MM_EINVAL;
    if (!fast_numbers(a, serial, xyz, bfactor))
        return write_atom_printf(f, a, serial, xyz, bfactor, err);
    char line[160], res[8], *p = line;
    p = put_left(p, a->hetatm ? "HETATM" : "ATOM", 6);
    p = put_int(p, serial, 5);
    *p++ = ' ';
    if (a->name_raw[0]) {
        p = put_left(p, a->name_raw, 4);
    } else if (strlen(a->name) < 4 && strlen(a->element) == 1) {
        *p++ = ' ';
        p = put_left(p, a->name, 3);
    } else {
        p = put_left(p, a->name, 4);
    }
    *p++ = a->altloc ? a->altloc : ' ';
    p = put_left(p, a->resname, 4);
    *p++ = a->chain[0] ? a->chain[0] : ' ';
    if (a->resseq > -1000 && a->resseq < 10000)
        p = put_int(p, a->resseq, 4);
    else if (!mm_pdb_hy36_encode(a->resseq, 4, res))
        p = put_right(p, res, strlen(res), 4);
    else
        p = put_int(p, a->resseq % 10000, 4);
    *p++ = a->icode ? a->icode : ' ';
    p = put_left(p, "", 3);
    for (int d = 0; d < 3; d++)
        p = put_fixed(p, xyz[d], 3, 8);
    p = put_fixed(p, a->occupancy, 2, 6);
    p = put_fixed(p, bfactor, 2, 6);
    p = put_left(p, "", 6);
    p = put_left(p, a->segid, 4);
    p = put_right(p, a->element, strlen(a->element), 2);
    if (a->charge) {
        *p++ = (char)('0' + abs(a->charge) % 10);
        *p++ = a->charge < 0 ? '-' : '+';
    } else {
        p = put_left(p, "", 2);
    }
    *p++ = '\n';
    fwrite(line, 1, (size_t)(p - line), f);
    return MM_OK;
}

/* A record other than ATOM/HETATM, padded to the 80 columns of the format
 * (strict readers, Biopython's among them, refuse a short END). */
static void put_record(FILE *f, const char *text)
{
    fprintf(f, "%-80.80s\n", text);
}

/* TER closes a polymer chain: after the last ATOM record of a run of one
 * chain id, so that HETATM residues inside the polymer (phosphoserine)
 * stay in it and the chain's ligands and water come after its TER. */
static int ends_chain(const mm_atom *atoms, size_t natoms, size_t i)
{
    if (atoms[i].hetatm)
        return 0;
    for (size_t j = i + 1; j < natoms && !strcmp(atoms[j].chain, atoms[i].chain); j++)
        if (!atoms[j].hetatm)
            return 0;
    return 1;
}

static void write_ter(FILE *f, const mm_atom *a, int serial)
{
    char ser[8], res[8], line[96];
    if (mm_pdb_hy36_encode(serial, 5, ser))
        snprintf(ser, sizeof ser, "%5s", "");
    if (mm_pdb_hy36_encode(a->resseq, 4, res))
        snprintf(res, sizeof res, "%4d", a->resseq % 10000);
    snprintf(line, sizeof line, "TER   %5s      %-4.4s%c%4s%c", ser, a->resname,
             a->chain[0] ? a->chain[0] : ' ', res, a->icode ? a->icode : ' ');
    put_record(f, line);
}

/* What a PDB record cannot hold, refused with the alternative named. */
static int check_names(const mm_atom *a, mm_err *err)
{
    if (strlen(a->chain) > 1)
        return mm_err_set(err, MM_EINVAL, "chain id '%s' (atom %d): a chain id of more than 1 "
                          "character does not fit PDB's column 22; write mmCIF (.cif) instead",
                          a->chain, a->serial);
    if (strlen(a->resname) > 4)
        return mm_err_set(err, MM_EINVAL, "residue name '%s' (atom %d): a residue name of more "
                          "than 4 characters does not fit PDB's columns 18-21; write mmCIF "
                          "(.cif) instead", a->resname, a->serial);
    return MM_OK;
}

static int write_records(FILE *f, const mm_atom *atoms, size_t natoms, const double *xyz,
                         const double *bfactor, int ter, mm_err *err)
{
    for (size_t i = 0; i < natoms; i++) {
        const double *p = xyz ? xyz + 3 * i : atoms[i].xyz;
        int serial = atoms[i].serial > 0 ? atoms[i].serial : (int)(i + 1);
        int rc = check_names(&atoms[i], err);
        if (!rc)
            rc = write_atom(f, &atoms[i], serial, p, bfactor ? bfactor[i] : atoms[i].bfactor, err);
        if (rc)
            return rc;
        if (ter && ends_chain(atoms, natoms, i))
            write_ter(f, &atoms[i], serial + 1);
    }
    return MM_OK;
}

int mm_pdb_write_records(FILE *f, const mm_atom *atoms, size_t natoms, const double *xyz,
                         mm_err *err)
{
    return write_records(f, atoms, natoms, xyz, NULL, 1, err);
}

int mm_pdb_check_models(size_t n, mm_err *err)
{
    if (n > MM_PDB_MAX_MODELS)
        return mm_err_set(err, MM_EINVAL, "model %zu: PDB holds at most %d models (MODEL "
                          "columns 11-14); write a trajectory as .dcd or .xtc (with its PDB "
                          "topology) or as mmCIF (.cif)", n, MM_PDB_MAX_MODELS);
    return MM_OK;
}

int mm_pdb_write_model(FILE *f, size_t serial, mm_err *err)
{
    char line[32];
    if (serial < 1)
        return mm_err_set(err, MM_EINVAL, "model serials start at 1");
    if (mm_pdb_check_models(serial, err))
        return MM_EINVAL;
    snprintf(line, sizeof line, "MODEL     %4zu", serial);
    put_record(f, line);
    return MM_OK;
}

void mm_pdb_write_endmdl(FILE *f)
{
    put_record(f, "ENDMDL");
}

int mm_pdb_write_end(FILE *f, mm_err *err)
{
    put_record(f, "END");
    if (ferror(f))
        return mm_err_set(err, MM_EIO, "write error");
    return MM_OK;
}

int mm_pdb_write(FILE *f, const mm_atom *atoms, size_t natoms, const double *xyz,
                 size_t nframes, int always_models, mm_err *err)
{
    return mm_pdb_write_b(f, atoms, natoms, xyz, NULL, nframes, always_models, err);
}

int mm_pdb_write_frame(FILE *f, const mm_atom *atoms, size_t natoms, const double *xyz,
                       const double *bfactor, size_t model, mm_err *err)
{
    int rc = model ? mm_pdb_write_model(f, model, err) : MM_OK;
    if (!rc)
        rc = write_records(f, atoms, natoms, xyz, bfactor, 1, err);
    if (!rc && model)
        mm_pdb_write_endmdl(f);
    return rc;
}

int mm_pdb_write_b(FILE *f, const mm_atom *atoms, size_t natoms, const double *xyz,
                   const double *bfactor, size_t nframes, int always_models, mm_err *err)
{
    int models = nframes > 1 || always_models;
    if (models && mm_pdb_check_models(nframes, err))
        return MM_EINVAL;
    for (size_t fr = 0; fr < nframes; fr++) {
        int rc = mm_pdb_write_frame(f, atoms, natoms, xyz ? xyz + 3 * fr * natoms : NULL,
                                    bfactor ? bfactor + fr * natoms : NULL,
                                    models ? fr + 1 : 0, err);
        if (rc)
            return rc;
    }
    return mm_pdb_write_end(f, err);
}

void mm_pdb_name_raw(const char *name, const char *element, char out[5])
{
    if (strlen(name) < 4 && element[1] == '\0')
        snprintf(out, 5, " %-3.3s", name);
    else
        snprintf(out, 5, "%-4.4s", name);
}
