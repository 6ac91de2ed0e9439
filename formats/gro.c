#include "formats/gro.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "formats/pdb.h"

/* The first atom line decides the coordinate field width (GROMACS writes
 * %8.3f by default, wider fields at higher precision); wider than this is
 * not a .gro file. */
#define GRO_MAX_WIDTH 24
#define GRO_MIN_WIDTH 4
/* An atom count beyond this is garbage, not a system. */
#define GRO_MAX_ATOMS 100000000L

typedef struct reader {
    mm_lines *r;
    mm_mol *m;
    mm_gro_frame *frames;
    size_t nframes, cap;
} reader;

static int fail_at(mm_lines *r, const char *what, mm_err *err)
{
    return mm_err_set(err, MM_EPARSE, "%s:%zu: %s", mm_lines_name(r), mm_lines_number(r), what);
}

/* Copies line[from, from + w) (blank past the end) into out, trimmed. */
static void field(const char *line, size_t len, size_t from, size_t w, char *out)
{
    size_t k = 0;
    for (size_t c = from; c < from + w && c < len; c++)
        out[k++] = line[c];
    out[k] = '\0';
    while (k && (out[k - 1] == ' ' || out[k - 1] == '\t'))
        out[--k] = '\0';
    size_t lead = strspn(out, " \t");
    memmove(out, out + lead, k - lead + 1);
}

static int blank_from(const char *line, size_t len, size_t from)
{
    for (size_t c = from; c < len; c++)
        if (line[c] != ' ' && line[c] != '\t')
            return 0;
    return 1;
}

/* A real filling a (trimmed) field; 0 on success. */
static int parse_real(const char *s, double *v)
{
    char *end;
    if (!*s)
        return -1;
    errno = 0;
    double d = strtod(s, &end);
    if (end == s || *end || errno == ERANGE || !isfinite(d))
        return -1;
    *v = d;
    return 0;
}

/* A whole number filling a (trimmed) field; 0 on success. */
static int parse_long(const char *s, long *v)
{
    char *end;
    if (!*s)
        return -1;
    errno = 0;
    long d = strtol(s, &end, 10);
    if (end == s || *end || errno)
        return -1;
    *v = d;
    return 0;
}

/* The distance between the first two decimal points after column 20: the
 * width of every coordinate field of the frame; 0 when there is none. */
static size_t coord_width(const char *line, size_t len)
{
    const char *p1 = len > 20 ? memchr(line + 20, '.', len - 20) : NULL;
    const char *p2 = p1 ? memchr(p1 + 1, '.', len - (size_t)(p1 + 1 - line)) : NULL;
    size_t w = p2 ? (size_t)(p2 - p1) : 0;
    return w >= GRO_MIN_WIDTH && w <= GRO_MAX_WIDTH ? w : 0;
}

/* Three reals of width w from column `from`; 0 on success. */
static int three_reals(const char *line, size_t len, size_t from, size_t w, double v[3])
{
    char buf[GRO_MAX_WIDTH + 1];
    for (int k = 0; k < 3; k++) {
        field(line, len, from + (size_t)k * w, w, buf);
        if (parse_real(buf, &v[k]))
            return -1;
    }
    return 0;
}

/* Copies a trimmed name into dst of size n; -1 when it does not fit. */
static int put_name(char *dst, size_t n, const char *src)
{
    if (strlen(src) >= n)
        return -1;
    memcpy(dst, src, strlen(src) + 1);
    return 0;
}

static int parse_names(mm_lines *r, const char *line, size_t len, mm_atom *a, mm_err *err)
{
    char rn[8], nm[8];
    char msg[96];
    field(line, len, 5, 5, rn);
    field(line, len, 10, 5, nm);
    if (!nm[0])
        return fail_at(r, "atom name (columns 11-15) is blank", err);
    if (put_name(a->resname, sizeof a->resname, rn)) {
        snprintf(msg, sizeof msg, "residue name '%s' is longer than %zu characters", rn,
                 sizeof a->resname - 1);
        return fail_at(r, msg, err);
    }
    if (put_name(a->name, sizeof a->name, nm)) {
        snprintf(msg, sizeof msg, "atom name '%s' is longer than %zu characters", nm,
                 sizeof a->name - 1);
        return fail_at(r, msg, err);
    }
    /* GROMACS names are left-justified (the CHARMM/AMBER habit), which is
     * how the PDB rules read a name starting in column 13. */
    char raw[5];
    snprintf(raw, sizeof raw, "%-4.4s", a->name);
    mm_pdb_infer_element(raw, a->resname, a->element);
    a->element_inferred = 1;
    mm_pdb_name_raw(a->name, a->element, a->name_raw);
    return MM_OK;
}

static int parse_atom(mm_lines *r, const char *line, size_t len, size_t w, long index,
                      mm_atom *a, mm_err *err)
{
    char buf[8];
    long resid, num;
    memset(a, 0, sizeof *a);
    field(line, len, 0, 5, buf);
    if (parse_long(buf, &resid))
        return fail_at(r, "residue number (columns 1-5) is not a number", err);
    field(line, len, 15, 5, buf);
    if (parse_long(buf, &num))
        return fail_at(r, "atom number (columns 16-20) is not a number", err);
    int rc = parse_names(r, line, len, a, err);
    if (rc)
        return rc;
    if (len < 20 + 3 * w || three_reals(line, len, 20, w, a->xyz))
        return fail_at(r, "atom line needs three coordinates (nm) after column 20", err);
    double vel[3];
    if (!blank_from(line, len, 20 + 3 * w)
        && (three_reals(line, len, 20 + 3 * w, w, vel) || !blank_from(line, len, 20 + 6 * w)))
        return fail_at(r, "text after the coordinates is not three velocities", err);
    for (int k = 0; k < 3; k++) {
        a->xyz[k] *= 10.0;
        if (fabs(a->xyz[k]) > MM_COORD_MAX)
            return fail_at(r, "coordinate is beyond the accepted range", err);
    }
    a->resseq = (int)resid;
    a->serial = (int)index + 1;
    a->altloc = ' ';
    a->icode = ' ';
    a->occupancy = 1.0;
    a->line = mm_lines_number(r);
    return MM_OK;
}

/* The title's "t= 12.5" and "step= 100", as GROMACS writes them. */
static void parse_title(const char *line, mm_gro_frame *f)
{
    const char *t = strstr(line, "t=");
    while (t && t > line && !(t[-1] == ' ' || t[-1] == '\t'))
        t = strstr(t + 2, "t=");
    f->step = -1;
    if (t) {
        char *end;
        errno = 0;
        double v = strtod(t + 2, &end);
        if (end != t + 2 && !errno && isfinite(v)) {
            f->time_ps = v;
            f->has_time = 1;
        }
    }
    const char *s = strstr(line, "step=");
    if (s) {
        char *end;
        errno = 0;
        long v = strtol(s + 5, &end, 10);
        if (end != s + 5 && !errno)
            f->step = v;
    }
}

static double angle_deg(const double *u, const double *v)
{
    double uu = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    double vv = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (uu == 0 || vv == 0)
        return 90.0;
    double c = (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) / (uu * vv);
    c = c > 1 ? 1 : c < -1 ? -1 : c;
    return acos(c) * 180.0 / M_PI;
}

/* The box line: 3 numbers (a rectangular box) or 9 (the triclinic vectors
 * in GROMACS order v1x v2y v3z v1y v1z v2x v2z v3x v3y), nm. */
static int parse_box(mm_lines *r, const char *line, mm_gro_frame *f, mm_err *err)
{
    double b[10];
    int n = 0;
    const char *p = line;
    for (;;) {
        while (*p == ' ' || *p == '\t')
            p++;
        if (!*p)
            break;
        char *end;
        errno = 0;
        double v = strtod(p, &end);
        if (end == p || errno == ERANGE || !isfinite(v) || (*end && *end != ' ' && *end != '\t')
            || n == 10 || fabs(v) > MM_COORD_MAX / 10)
            return fail_at(r, "box line needs 3 or 9 numbers (nm)", err);
        b[n++] = v;
        p = end;
    }
    if (n != 3 && n != 9)
        return fail_at(r, "box line needs 3 or 9 numbers (nm)", err);
    double A[3] = {b[0], n == 9 ? b[3] : 0, n == 9 ? b[4] : 0};
    double B[3] = {n == 9 ? b[5] : 0, b[1], n == 9 ? b[6] : 0};
    double C[3] = {n == 9 ? b[7] : 0, n == 9 ? b[8] : 0, b[2]};
    const double *v[3] = {A, B, C};
    int zero = 1;
    for (int k = 0; k < n; k++)
        zero &= b[k] == 0;
    f->has_cell = !zero;
    for (int k = 0; k < 3 && !zero; k++)
        f->cell[k] = 10.0 * sqrt(v[k][0] * v[k][0] + v[k][1] * v[k][1] + v[k][2] * v[k][2]);
    if (!zero) {
        f->cell[3] = angle_deg(B, C);
        f->cell[4] = angle_deg(A, C);
        f->cell[5] = angle_deg(A, B);
    }
    return MM_OK;
}

static int parse_count(mm_lines *r, const char *line, long *count, mm_err *err)
{
    char buf[32];
    size_t n = strlen(line);
    if (n >= sizeof buf || !n)
        return fail_at(r, "expected the atom count (a whole number)", err);
    field(line, n, 0, n, buf);
    if (parse_long(buf, count) || *count < 0)
        return fail_at(r, "expected the atom count (a whole number)", err);
    if (*count > GRO_MAX_ATOMS)
        return fail_at(r, "atom count is absurdly large", err);
    return MM_OK;
}

static int add_frame(reader *rd, const char *title, mm_err *err)
{
    if (rd->nframes == rd->cap) {
        size_t cap = rd->cap ? 2 * rd->cap : 8;
        mm_gro_frame *nf = mm_realloc_array(rd->frames, cap, sizeof *nf);
        if (!nf)
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        rd->frames = nf;
        rd->cap = cap;
    }
    mm_gro_frame *f = &rd->frames[rd->nframes++];
    memset(f, 0, sizeof *f);
    parse_title(title, f);
    if (!rd->m->title && *title && !(rd->m->title = strdup(title)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    return mm_mol_add_model(rd->m, (int)rd->nframes, err);
}

/* Next line, where the end of the input is an error naming what is missing. */
static int need_line(mm_lines *r, const char **line, size_t *len, const char *what, mm_err *err)
{
    int rc = mm_lines_next(r, line, len, err);
    if (rc == MM_EEMPTY)
        return mm_err_set(err, MM_EPARSE, "%s:%zu: the file ends before %s", mm_lines_name(r),
                          mm_lines_number(r), what);
    return rc;
}

/* Residue numbers count 0 again after 99999: every new run of zeros after
 * the first atom starts a wrap (as MDAnalysis' GROParser reads it). */
static int unwrap_resid(long resid, long prev, long *wraps, size_t i)
{
    if (resid == 0 && i > 0 && prev != 0)
        (*wraps)++;
    return (int)(resid + 100000L * *wraps);
}

static int read_atoms(reader *rd, long count, mm_err *err)
{
    const char *line;
    size_t len, w = 0;
    long wraps = 0, prev = 0;
    for (long i = 0; i < count; i++) {
        mm_atom a;
        int rc = need_line(rd->r, &line, &len, "the frame's last atom line", err);
        if (!rc && !w && !(w = coord_width(line, len)))
            rc = fail_at(rd->r, "atom line needs three coordinates (nm) after column 20", err);
        if (rc || (rc = parse_atom(rd->r, line, len, w, i, &a, err)))
            return rc;
        long resid = a.resseq;
        a.resseq = unwrap_resid(resid, prev, &wraps, (size_t)i);
        prev = resid;
        if ((rc = mm_mol_add_atom(rd->m, &a, err)))
            return rc;
    }
    return MM_OK;
}

/* One frame after its title line: count, atoms, box. */
static int read_frame(reader *rd, const char *title, mm_err *err)
{
    const char *line;
    size_t len;
    long count;
    int rc = add_frame(rd, title, err);
    if (!rc)
        rc = need_line(rd->r, &line, &len, "the atom count (line 2 of a frame)", err);
    if (!rc)
        rc = parse_count(rd->r, line, &count, err);
    if (!rc)
        rc = read_atoms(rd, count, err);
    if (!rc)
        rc = need_line(rd->r, &line, &len, "the box line", err);
    if (!rc)
        rc = parse_box(rd->r, line, &rd->frames[rd->nframes - 1], err);
    return rc;
}

static int read_all(reader *rd, mm_err *err)
{
    const char *line;
    size_t len;
    int rc;
    while ((rc = mm_lines_next(rd->r, &line, &len, err)) == MM_OK) {
        char *title = strdup(line);
        if (!title)
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        /* A blank line at the end is no frame. */
        if (rd->nframes && blank_from(title, len, 0)) {
            const char *next;
            size_t nlen;
            rc = mm_lines_next(rd->r, &next, &nlen, err);
            if (rc == MM_EEMPTY) {
                free(title);
                break;
            }
            free(title);
            return rc ? rc : fail_at(rd->r, "a frame needs a title line before its atom count",
                                     err);
        }
        rc = read_frame(rd, title, err);
        free(title);
        if (rc)
            return rc;
    }
    return rc == MM_EEMPTY ? MM_OK : rc;
}

int mm_gro_read_lines(mm_lines *r, mm_mol **out, mm_gro_frame **frames, mm_err *err)
{
    reader rd = {r, NULL, NULL, 0, 0};
    int rc = mm_mol_create(mm_lines_name(r), "gro", &rd.m, err);
    if (!rc)
        rc = read_all(&rd, err);
    if (!rc && rd.m->natoms == 0)
        rc = mm_err_set(err, MM_EEMPTY, "%s: no atoms", mm_lines_name(r));
    if (rc) {
        mm_mol_free(rd.m);
        free(rd.frames);
        return rc;
    }
    if (rd.frames[0].has_cell) {
        memcpy(rd.m->cell, rd.frames[0].cell, sizeof rd.m->cell);
        rd.m->has_cell = 1;
    }
    *out = rd.m;
    if (frames)
        *frames = rd.frames;
    else
        free(rd.frames);
    return MM_OK;
}

/* The n-th line of data (0-based) as [*s, *s + *len); 0 when it exists. */
static int nth_line(const char *data, size_t len, int n, const char **s, size_t *l)
{
    size_t i = 0;
    for (int k = 0; k < n; k++) {
        const char *nl = memchr(data + i, '\n', len - i);
        if (!nl)
            return -1;
        i = (size_t)(nl - data) + 1;
    }
    const char *nl = memchr(data + i, '\n', len - i);
    if (!nl)
        return -1;
    *s = data + i;
    *l = (size_t)(nl - *s);
    if (*l && (*s)[*l - 1] == '\r')
        (*l)--;
    return 0;
}

int mm_gro_sniff(const char *data, size_t len)
{
    const char *s;
    size_t l;
    char buf[40];
    long count, num;
    if (nth_line(data, len, 1, &s, &l) || l == 0 || l >= 32)
        return 0;
    field(s, l, 0, l, buf);
    if (parse_long(buf, &count) || count <= 0 || nth_line(data, len, 2, &s, &l) || l < 44)
        return 0;
    field(s, l, 0, 5, buf);
    if (parse_long(buf, &num))
        return 0;
    field(s, l, 15, 5, buf);
    size_t w = coord_width(s, l);
    double v[3];
    return !parse_long(buf, &num) && w && l >= 20 + 3 * w && !three_reals(s, l, 20, w, v);
}
