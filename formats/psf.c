#include "formats/psf.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "formats/pdb.h"

/* More atoms than this in a header is garbage, not a system. */
#define PSF_MAX_ATOMS 100000000L

/* Standard atomic masses (IUPAC, conventional values) of the elements that
 * occur in simulated biomolecules, ligands, ions and solvents. */
static const struct {
    const char *sym;
    double mass;
} masses[] = {
    {"H", 1.008},    {"He", 4.0026},  {"Li", 6.94},    {"Be", 9.0122},  {"B", 10.81},
    {"C", 12.011},   {"N", 14.007},   {"O", 15.999},   {"F", 18.998},   {"Ne", 20.180},
    {"Na", 22.990},  {"Mg", 24.305},  {"Al", 26.982},  {"Si", 28.085},  {"P", 30.974},
    {"S", 32.06},    {"Cl", 35.45},   {"K", 39.098},   {"Ar", 39.948},  {"Ca", 40.078},
    {"Ti", 47.867},  {"V", 50.942},   {"Cr", 51.996},  {"Mn", 54.938},  {"Fe", 55.845},
    {"Co", 58.933},  {"Ni", 58.693},  {"Cu", 63.546},  {"Zn", 65.38},   {"Ga", 69.723},
    {"As", 74.922},  {"Se", 78.971},  {"Br", 79.904},  {"Kr", 83.798},  {"Rb", 85.468},
    {"Sr", 87.62},   {"Mo", 95.95},   {"Ru", 101.07},  {"Rh", 102.91},  {"Pd", 106.42},
    {"Ag", 107.87},  {"Cd", 112.41},  {"Sn", 118.71},  {"I", 126.90},   {"Xe", 131.29},
    {"Cs", 132.91},  {"Ba", 137.33},  {"Gd", 157.25},  {"Pt", 195.08},  {"Au", 196.97},
    {"Hg", 200.59},  {"Pb", 207.2},   {"U", 238.03},
};

/* The CHARMM-GUI segment names whose last letter is the chain. */
static const char *const gui_prefixes[] = {"PRO", "DNA", "RNA", "HET", "CAR", "GLC"};

const char *mm_psf_element_from_mass(double mass)
{
    const char *best = NULL;
    double d = 0.1;
    for (size_t i = 0; i < sizeof masses / sizeof masses[0]; i++)
        if (fabs(masses[i].mass - mass) < d) {
            d = fabs(masses[i].mass - mass);
            best = masses[i].sym;
        }
    return best;
}

static int fail_at(mm_lines *r, const char *what, mm_err *err)
{
    return mm_err_set(err, MM_EPARSE, "%s:%zu: %s", mm_lines_name(r), mm_lines_number(r), what);
}

/* The fields of one atom line, as trimmed copies. */
typedef struct fields {
    char id[24], seg[24], resid[24], resname[24], name[24], type[24], charge[40], mass[40];
} fields;

/* Copies line[from, from + w) (clipped at len) into out of size n, trimmed. */
static void cut(const char *line, size_t len, size_t from, size_t w, char *out, size_t n)
{
    size_t k = 0;
    for (size_t c = from; c < from + w && c < len && k + 1 < n; c++)
        out[k++] = line[c];
    out[k] = '\0';
    while (k && (out[k - 1] == ' ' || out[k - 1] == '\t'))
        out[--k] = '\0';
    size_t lead = strspn(out, " \t");
    memmove(out, out + lead, k - lead + 1);
}

/* Splits on blanks into at most max tokens of the fields' sizes; returns
 * the number of tokens on the line (which may exceed max). */
static int split(const char *line, fields *f)
{
    char *dst[8] = {f->id, f->seg, f->resid, f->resname, f->name, f->type, f->charge, f->mass};
    size_t cap[8] = {24, 24, 24, 24, 24, 24, 40, 40};
    int k = 0;
    const char *p = line;
    for (;;) {
        while (*p == ' ' || *p == '\t')
            p++;
        if (!*p)
            return k;
        size_t n = strcspn(p, " \t");
        if (k < 8)
            cut(p, n, 0, n, dst[k], cap[k]);
        k++;
        p += n;
    }
}

/* The column layouts of psffres.src: standard and EXT. */
static void columns(const char *line, size_t len, int ext, fields *f)
{
    static const size_t std[8][2] = {{0, 8}, {9, 4}, {14, 4}, {19, 4}, {24, 4},
                                     {29, 4}, {34, 14}, {48, 14}};
    static const size_t wide[8][2] = {{0, 10}, {11, 8}, {20, 8}, {29, 8}, {38, 8},
                                      {47, 4}, {52, 14}, {66, 14}};
    const size_t (*c)[2] = ext ? wide : std;
    cut(line, len, c[0][0], c[0][1], f->id, sizeof f->id);
    cut(line, len, c[1][0], c[1][1], f->seg, sizeof f->seg);
    cut(line, len, c[2][0], c[2][1], f->resid, sizeof f->resid);
    cut(line, len, c[3][0], c[3][1], f->resname, sizeof f->resname);
    cut(line, len, c[4][0], c[4][1], f->name, sizeof f->name);
    cut(line, len, c[5][0], c[5][1], f->type, sizeof f->type);
    cut(line, len, c[6][0], c[6][1], f->charge, sizeof f->charge);
    cut(line, len, c[7][0], c[7][1], f->mass, sizeof f->mass);
}

static int whole(const char *s, long *v)
{
    char *end;
    errno = 0;
    long d = strtol(s, &end, 10);
    if (end == s || *end || errno)
        return -1;
    *v = d;
    return 0;
}

static int real(const char *s, double *v)
{
    char *end;
    errno = 0;
    double d = strtod(s, &end);
    if (end == s || *end || errno == ERANGE || !isfinite(d))
        return -1;
    *v = d;
    return 0;
}

/* A residue number with an optional one-letter insertion code ("56A"). */
static int resid_icode(const char *s, long *v, char *icode)
{
    char num[24];
    size_t n = strlen(s);
    *icode = ' ';
    if (n > 1 && isalpha((unsigned char)s[n - 1]) && n < sizeof num) {
        *icode = s[n - 1];
        memcpy(num, s, n - 1);
        num[n - 1] = '\0';
        return whole(num, v);
    }
    return whole(s, v);
}

/* 0 when the fields hold a valid atom (numbers where numbers belong). */
static int fields_ok(const fields *f, long *id, long *resid, char *icode, double *mass)
{
    double charge;
    return whole(f->id, id) || *id <= 0 || *id > INT32_MAX || resid_icode(f->resid, resid, icode)
        || *resid < -100000000L || *resid > 100000000L || !f->name[0] || real(f->charge, &charge)
        || real(f->mass, mass) || *mass < 0;
}

static void chain_from_segid(const char *seg, char *chain, size_t n)
{
    size_t len = strlen(seg);
    chain[0] = '\0';
    if (len == 1) {
        snprintf(chain, n, "%s", seg);
        return;
    }
    for (size_t i = 0; len == 4 && i < sizeof gui_prefixes / sizeof gui_prefixes[0]; i++)
        if (!strncmp(seg, gui_prefixes[i], 3) && isupper((unsigned char)seg[3]))
            snprintf(chain, n, "%c", seg[3]);
}

static int copy_name(mm_lines *r, char *dst, size_t n, const char *src, const char *what,
                     mm_err *err)
{
    char msg[128];
    if (strlen(src) < n) {
        memcpy(dst, src, strlen(src) + 1);
        return MM_OK;
    }
    snprintf(msg, sizeof msg, "%s '%.24s' is longer than %zu characters", what, src, n - 1);
    return fail_at(r, msg, err);
}

static void set_element(mm_atom *a, double mass)
{
    const char *el = mm_psf_element_from_mass(mass);
    char raw[5];
    /* A massless particle is a virtual site (TIP4P's lone pair), no atom. */
    if (mass < 0.5) {
        snprintf(a->element, sizeof a->element, "X");
    } else if (el) {
        snprintf(a->element, sizeof a->element, "%s", el);
    } else {
        snprintf(raw, sizeof raw, "%-4.4s", a->name);
        mm_pdb_infer_element(raw, a->resname, a->element);
    }
    a->element_inferred = 1;
    mm_pdb_name_raw(a->name, a->element, a->name_raw);
}

/* One atom line: by whitespace when every field is there, else by the
 * header's column layout. */
static int parse_atom(mm_lines *r, const char *line, size_t len, int ext, mm_atom *a,
                      mm_err *err)
{
    fields f;
    long id, resid;
    double mass;
    char icode;
    memset(a, 0, sizeof *a);
    if (split(line, &f) < 9 || fields_ok(&f, &id, &resid, &icode, &mass)) {
        columns(line, len, ext, &f);
        if (fields_ok(&f, &id, &resid, &icode, &mass))
            return fail_at(r, "atom line needs id, segid, resid, resname, name, type, charge "
                           "and mass (PSF columns)", err);
    }
    int rc = copy_name(r, a->name, sizeof a->name, f.name, "atom name", err);
    if (!rc)
        rc = copy_name(r, a->resname, sizeof a->resname, f.resname, "residue name", err);
    if (!rc)
        rc = copy_name(r, a->segid, sizeof a->segid, f.seg, "segment id", err);
    if (rc)
        return rc;
    chain_from_segid(a->segid, a->chain, sizeof a->chain);
    set_element(a, mass);
    a->serial = (int)id;
    a->resseq = (int)resid;
    a->icode = icode;
    a->altloc = ' ';
    a->occupancy = 1.0;
    a->line = mm_lines_number(r);
    return MM_OK;
}

/* A section header "  N !NAME..." : 1 and *n when line is one for name. */
static int section(const char *line, const char *name, long *n)
{
    char *end;
    errno = 0;
    long v = strtol(line, &end, 10);
    if (end == line || errno || v < 0)
        return 0;
    const char *bang = strchr(end, '!');
    if (!bang || strncmp(bang + 1, name, strlen(name)))
        return 0;
    *n = v;
    return 1;
}

/* Reads lines up to the header of section name; 0 when the input ends first. */
static int find_section(mm_lines *r, const char *name, long *n, int *found, mm_err *err)
{
    const char *line;
    size_t len;
    int rc;
    *found = 0;
    while ((rc = mm_lines_next(r, &line, &len, err)) == MM_OK)
        if (section(line, name, n)) {
            *found = 1;
            return MM_OK;
        }
    return rc == MM_EEMPTY ? MM_OK : rc;
}

static int read_atoms(mm_lines *r, mm_mol *m, long natom, int ext, mm_err *err)
{
    const char *line;
    size_t len;
    for (long i = 0; i < natom; i++) {
        mm_atom a;
        int rc = mm_lines_next(r, &line, &len, err);
        if (rc == MM_EEMPTY)
            return mm_err_set(err, MM_EPARSE, "%s:%zu: the file ends after %ld of %ld atoms",
                              mm_lines_name(r), mm_lines_number(r), i, natom);
        if (rc || (rc = parse_atom(r, line, len, ext, &a, err)) || (rc = mm_mol_add_atom(m, &a, err)))
            return rc;
    }
    return MM_OK;
}

/* The bond list: 2 * nbond atom indices (1-based), four pairs a line. */
static int read_bonds(mm_lines *r, mm_mol *m, long nbond, mm_err *err)
{
    const char *line;
    size_t len;
    long want = 2 * nbond, got = 0, first = 0;
    while (got < want) {
        int rc = mm_lines_next(r, &line, &len, err);
        if (rc == MM_EEMPTY)
            return mm_err_set(err, MM_EPARSE, "%s:%zu: the file ends after %ld of %ld bonds",
                              mm_lines_name(r), mm_lines_number(r), got / 2, nbond);
        if (rc)
            return rc;
        const char *p = line;
        for (;;) {
            char *end;
            while (*p == ' ' || *p == '\t')
                p++;
            if (!*p)
                break;
            errno = 0;
            long v = strtol(p, &end, 10);
            if (end == p || errno || (*end && *end != ' ' && *end != '\t') || got == want)
                return fail_at(r, "bond list needs whole numbers, two per bond", err);
            if (v < 1 || (size_t)v > m->natoms)
                return fail_at(r, "bond names an atom index beyond the atom list", err);
            if (got++ % 2 == 0)
                first = v;
            else if ((rc = mm_mol_add_conect(m, m->atoms[first - 1].serial,
                                             m->atoms[v - 1].serial, err)))
                return rc;
            p = end;
        }
    }
    return MM_OK;
}

/* "PSF" and its flags on the first line; *ext when the columns are EXT. */
static int read_header(mm_lines *r, int *ext, mm_err *err)
{
    const char *line;
    size_t len;
    int rc = mm_lines_next(r, &line, &len, err);
    if (rc == MM_EEMPTY)
        return mm_err_set(err, MM_EEMPTY, "%s: empty file", mm_lines_name(r));
    if (rc)
        return rc;
    while (*line == ' ')
        line++;
    if (strncmp(line, "PSF", 3) || (line[3] && line[3] != ' ' && line[3] != '\t'))
        return fail_at(r, "a PSF file starts with 'PSF' (and its flags: EXT, CHEQ, XPLOR, ...)",
                       err);
    *ext = strstr(line, " EXT") != NULL;
    return MM_OK;
}

/* The first title line, without CHARMM's "* " or X-PLOR's "REMARKS". */
static int read_title(mm_lines *r, mm_mol *m, long ntitle, mm_err *err)
{
    const char *line;
    size_t len;
    for (long i = 0; i < ntitle; i++) {
        int rc = mm_lines_next(r, &line, &len, err);
        if (rc == MM_EEMPTY)
            return fail_at(r, "the file ends inside its title", err);
        if (rc)
            return rc;
        const char *p = line + strspn(line, " *");
        if (!strncmp(p, "REMARKS", 7))
            p += 7;
        p += strspn(p, " ");
        if (!m->title && *p && !(m->title = strdup(p)))
            return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    return MM_OK;
}

static int read_psf(mm_lines *r, mm_mol *m, mm_err *err)
{
    int ext = 0, found;
    long n;
    int rc = read_header(r, &ext, err);
    if (!rc)
        rc = find_section(r, "NTITLE", &n, &found, err);
    if (!rc && found)
        rc = read_title(r, m, n, err);
    if (!rc && found)
        rc = find_section(r, "NATOM", &n, &found, err);
    if (!rc && !found)
        rc = mm_err_set(err, MM_EPARSE, "%s: no !NTITLE and !NATOM sections", mm_lines_name(r));
    if (!rc && n > PSF_MAX_ATOMS)
        rc = fail_at(r, "atom count is absurdly large", err);
    if (!rc)
        rc = read_atoms(r, m, n, ext, err);
    if (!rc)
        rc = find_section(r, "NBOND", &n, &found, err);
    if (!rc && found && n > 8 * PSF_MAX_ATOMS)
        rc = fail_at(r, "bond count is absurdly large", err);
    if (!rc && found)
        rc = read_bonds(r, m, n, err);
    return rc;
}

int mm_psf_read_lines(mm_lines *r, mm_mol **out, mm_err *err)
{
    mm_mol *m;
    int rc = mm_mol_create(mm_lines_name(r), "psf", &m, err);
    if (rc)
        return rc;
    rc = read_psf(r, m, err);
    if (!rc && m->natoms == 0)
        rc = mm_err_set(err, MM_EEMPTY, "%s: no atoms", mm_lines_name(r));
    if (rc) {
        mm_mol_free(m);
        return rc;
    }
    *out = m;
    return MM_OK;
}
