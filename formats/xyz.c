#include "formats/xyz.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/elements.h"

/* The largest atom count we believe: beyond this a count line is garbage. */
#define MAX_XYZ_ATOMS 100000000L

static int fail_at(mm_lines *r, int code, const char *what, mm_err *err)
{
    return mm_err_set(err, code, "%s:%zu: %s", mm_lines_name(r), mm_lines_number(r), what);
}

/* Refuses the absurd numbers a finite double still allows (see MM_COORD_MAX). */
static int check_range(mm_lines *r, const double *xyz, double radius, mm_err *err)
{
    for (int k = 0; k < 3; k++)
        if (fabs(xyz[k]) > MM_COORD_MAX)
            return mm_err_set(err, MM_EPARSE, "%s:%zu: coordinate %g is beyond the accepted "
                              "range (|x| <= %g Å)", mm_lines_name(r), mm_lines_number(r), xyz[k],
                              MM_COORD_MAX);
    if (radius > MM_RADIUS_MAX)
        return mm_err_set(err, MM_EPARSE, "%s:%zu: radius %g is beyond the accepted range "
                          "(<= %g Å)", mm_lines_name(r), mm_lines_number(r), radius,
                          MM_RADIUS_MAX);
    return MM_OK;
}

static const char *skip_ws(const char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    return s;
}

/* Reads a real starting at *s, advancing *s; 0 on success. */
static int next_real(const char **s, double *v)
{
    const char *p = skip_ws(*s);
    char *end;
    errno = 0;
    double d = strtod(p, &end);
    if (end == p || errno == ERANGE || !isfinite(d) || (*end && *end != ' ' && *end != '\t'))
        return -1;
    *v = d;
    *s = end;
    return 0;
}

/* Element from an XYZ first column: an exact symbol ("C", "Cl", "ca" is
 * not), else the first letter of an atom name ("CA" → C, "OW" → O). */
static void xyz_element(const char *tok, char out[3])
{
    int z = 0;
    size_t n = strlen(tok);
    if (n <= 2 && isupper((unsigned char)tok[0])
        && (n == 1 || islower((unsigned char)tok[1])))
        z = mm_element_number(tok);
    if (!z && isdigit((unsigned char)tok[0]))
        z = atoi(tok) > 0 && atoi(tok) < 119 ? atoi(tok) : 0;
    if (!z && isalpha((unsigned char)tok[0])) {
        char one[2] = {tok[0], '\0'};
        z = mm_element_number(one);
    }
    snprintf(out, 3, "%s", mm_element_symbol(z));
}

static int parse_row(mm_lines *r, const char *line, size_t index, mm_atom *a, mm_err *err)
{
    char tok[32];
    const char *p = skip_ws(line);
    size_t n = 0;
    while (p[n] && p[n] != ' ' && p[n] != '\t')
        n++;
    if (n == 0)
        return fail_at(r, MM_EPARSE, "atom row is empty", err);
    snprintf(tok, sizeof tok, "%.*s", (int)(n < 31 ? n : 31), p);
    p += n;
    memset(a, 0, sizeof *a);
    for (int k = 0; k < 3; k++)
        if (next_real(&p, &a->xyz[k]))
            return fail_at(r, MM_EPARSE, "atom row needs a name and three finite coordinates", err);
    if (check_range(r, a->xyz, 0, err))
        return MM_EPARSE;
    snprintf(a->name, sizeof a->name, "%.4s", tok);
    xyz_element(tok, a->element);
    a->element_inferred = strcmp(tok, a->element) != 0;
    snprintf(a->resname, sizeof a->resname, "MOL");
    a->resseq = 1;
    a->serial = (int)index + 1;
    a->occupancy = 1.0;
    a->line = mm_lines_number(r);
    return MM_OK;
}

static int parse_count(mm_lines *r, const char *line, long *count, mm_err *err)
{
    const char *p = skip_ws(line);
    char *end;
    errno = 0;
    long v = strtol(p, &end, 10);
    if (end == p || *skip_ws(end) || errno)
        return fail_at(r, MM_EPARSE, "expected the atom count (a whole number)", err);
    if (v <= 0)
        return fail_at(r, MM_EPARSE, "atom count must be positive", err);
    if (v > MAX_XYZ_ATOMS)
        return fail_at(r, MM_EPARSE, "atom count is absurdly large", err);
    *count = v;
    return MM_OK;
}

static int read_frame(mm_lines *r, mm_mol *m, long count, mm_err *err)
{
    const char *line;
    size_t len;
    int rc = mm_lines_next(r, &line, &len, err);
    if (rc == MM_EEMPTY)
        return mm_err_set(err, MM_EPARSE, "%s:%zu: frame ends before its comment line",
                          mm_lines_name(r), mm_lines_number(r));
    if (rc)
        return rc;
    if (!m->title && len && !(m->title = strdup(line)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    if ((rc = mm_mol_add_model(m, (int)m->nmodels + 1, err)))
        return rc;
    for (long i = 0; i < count; i++) {
        mm_atom a;
        rc = mm_lines_next(r, &line, &len, err);
        if (rc == MM_EEMPTY) {
            char msg[96];
            snprintf(msg, sizeof msg, "frame has %ld atom rows, its count line says %ld", i, count);
            return fail_at(r, MM_EPARSE, msg, err);
        }
        if (rc || (rc = parse_row(r, line, (size_t)i, &a, err)) || (rc = mm_mol_add_atom(m, &a, err)))
            return rc;
    }
    return MM_OK;
}

int mm_xyz_read_lines(mm_lines *r, mm_mol **out, mm_err *err)
{
    mm_mol *m;
    const char *line;
    size_t len;
    int rc = mm_mol_create(mm_lines_name(r), "xyz", &m, err);
    if (rc)
        return rc;
    while ((rc = mm_lines_next(r, &line, &len, err)) == MM_OK) {
        long count = 0;
        if (*skip_ws(line) == '\0')
            continue;
        if ((rc = parse_count(r, line, &count, err)) || (rc = read_frame(r, m, count, err)))
            goto fail;
    }
    if (rc != MM_EEMPTY)
        goto fail;
    if (m->natoms == 0) {
        rc = mm_err_set(err, MM_EEMPTY, "%s: no atoms", mm_lines_name(r));
        goto fail;
    }
    *out = m;
    return MM_OK;
fail:
    mm_mol_free(m);
    return rc;
}

int mm_xyzr_read_lines(mm_lines *r, mm_mol **out, mm_err *err)
{
    mm_mol *m;
    const char *line;
    size_t len;
    int rc = mm_mol_create(mm_lines_name(r), "xyzr", &m, err);
    if (rc)
        return rc;
    while ((rc = mm_lines_next(r, &line, &len, err)) == MM_OK) {
        const char *p = line;
        mm_atom a;
        memset(&a, 0, sizeof a);
        if (*skip_ws(p) == '\0' || *skip_ws(p) == '#')
            continue;
        if (next_real(&p, &a.xyz[0]) || next_real(&p, &a.xyz[1]) || next_real(&p, &a.xyz[2])
            || next_real(&p, &a.radius) || a.radius <= 0) {
            rc = fail_at(r, MM_EPARSE, "expected 'x y z r' with a positive radius", err);
            goto fail;
        }
        if ((rc = check_range(r, a.xyz, a.radius, err)))
            goto fail;
        snprintf(a.name, sizeof a.name, "S");
        snprintf(a.element, sizeof a.element, "X");
        snprintf(a.resname, sizeof a.resname, "SPH");
        a.serial = (int)m->natoms + 1;
        a.resseq = a.serial;
        a.occupancy = 1.0;
        a.line = mm_lines_number(r);
        if ((rc = mm_mol_add_atom(m, &a, err)))
            goto fail;
    }
    if (rc != MM_EEMPTY)
        goto fail;
    if (m->natoms == 0) {
        rc = mm_err_set(err, MM_EEMPTY, "%s: no spheres", mm_lines_name(r));
        goto fail;
    }
    *out = m;
    return MM_OK;
fail:
    mm_mol_free(m);
    return rc;
}

int mm_xyz_write_frame(FILE *f, const mm_atom *atoms, size_t natoms, const double *xyz,
                       const char *comment, size_t number, mm_err *err)
{
    fprintf(f, "%zu\n", natoms);
    if (number)
        fprintf(f, "%s frame %zu\n", comment ? comment : "molmorph", number);
    else
        fprintf(f, "%s\n", comment ? comment : "molmorph");
    for (size_t i = 0; i < natoms; i++) {
        const double *p = xyz ? xyz + 3 * i : atoms[i].xyz;
        const char *sym = strcmp(atoms[i].element, "X") ? atoms[i].element : atoms[i].name;
        fprintf(f, "%-4s %12.5f %12.5f %12.5f\n", sym, p[0], p[1], p[2]);
    }
    if (ferror(f))
        return mm_err_set(err, MM_EIO, "write error");
    return MM_OK;
}

int mm_xyz_write(FILE *f, const mm_atom *atoms, size_t natoms, const double *xyz,
                 size_t nframes, const char *comment, mm_err *err)
{
    for (size_t fr = 0; fr < nframes; fr++) {
        int rc = mm_xyz_write_frame(f, atoms, natoms, xyz ? xyz + 3 * fr * natoms : NULL, comment,
                                    nframes > 1 ? fr + 1 : 0, err);
        if (rc)
            return rc;
    }
    return MM_OK;
}

int mm_xyzr_write(FILE *f, const mm_spheres *s, mm_err *err)
{
    for (size_t i = 0; i < s->n; i++)
        fprintf(f, "%.17g %.17g %.17g %.17g\n", s->xyz[3 * i], s->xyz[3 * i + 1],
                s->xyz[3 * i + 2], s->r[i]);
    if (ferror(f))
        return mm_err_set(err, MM_EIO, "write error");
    return MM_OK;
}
