/* formats/cif_write.c — the streaming mmCIF writer of formats/cif.h.
 *
 * Plain C: writing needs none of gemmi, only the CIF quoting rules.  All
 * models go in one _atom_site loop, told apart by pdbx_PDB_model_num, which
 * is what gemmi, PyMOL and Biopython read as models; _atom_site.id runs on
 * across models because it is the loop's key. mm_cif_sniff, the content test,
 * lives here too: it needs no C++ either.
 */
#define _GNU_SOURCE  /* fopencookie */
#include "formats/cif.h"

#include <ctype.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/types.h>
#include <zlib.h>

struct mm_cif_writer {
    FILE *f;
    const mm_atom *atoms;
    size_t natoms;
    int model;
    long id;
};

static const char *const columns[] = {
    "group_PDB", "id", "type_symbol", "label_atom_id", "label_alt_id", "label_comp_id",
    "label_asym_id", "label_seq_id", "pdbx_PDB_ins_code", "Cartn_x", "Cartn_y", "Cartn_z",
    "occupancy", "B_iso_or_equiv", "pdbx_formal_charge", "auth_seq_id", "auth_comp_id",
    "auth_asym_id", "auth_atom_id", "pdbx_PDB_model_num"};

/* 1 when s must be quoted to stay one CIF value: blanks inside, a leading
 * character with a meaning, or a word that CIF reserves. */
static int needs_quotes(const char *s)
{
    static const char *const reserved[] = {"data_", "save_", "loop_", "global_", "stop_"};
    if (!*s || strchr("_#$'\"[];", s[0]) || !strcmp(s, ".") || !strcmp(s, "?"))
        return 1;
    for (const char *p = s; *p; p++)
        if (isspace((unsigned char)*p))
            return 1;
    for (size_t k = 0; k < sizeof reserved / sizeof reserved[0]; k++)
        if (!strncasecmp(s, reserved[k], strlen(reserved[k])))
            return 1;
    return 0;
}

/* 1 when quote q inside s would end a value quoted with it: in CIF a quote
 * ends the value only when a blank (or the end) follows. */
static int closes(const char *s, char q)
{
    for (const char *p = s; *p; p++)
        if (*p == q && (!p[1] || isspace((unsigned char)p[1])))
            return 1;
    return 0;
}

/* Appends value s (quoted when needed; '.' when empty) and a space to
 * buf; returns the new end or NULL when s cannot be a CIF value. */
static char *put_value(char *p, const char *s)
{
    size_t n = strlen(s);
    if (!*s) {
        *p++ = '.';
    } else if (!needs_quotes(s)) {
        memcpy(p, s, n);
        p += n;
    } else {
        char q = closes(s, '\'') ? '"' : '\'';
        if (closes(s, q))
            return NULL;
        *p++ = q;
        memcpy(p, s, n);
        p += n;
        *p++ = q;
    }
    *p++ = ' ';
    return p;
}

int mm_cif_write_begin(FILE *f, const char *name, const mm_atom *atoms, size_t natoms,
                       mm_cif_writer **out, mm_err *err)
{
    mm_cif_writer *w = calloc(1, sizeof *w);
    if (!w)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    w->f = f;
    w->atoms = atoms;
    w->natoms = natoms;
    /* The block is named after the file: no directories, no extensions. */
    char block[64];
    size_t k = 0;
    const char *base = name && strrchr(name, '/') ? strrchr(name, '/') + 1 : name;
    if (!base || !*base || *base == '.' || !strcmp(base, "-"))
        base = "molmorph";
    for (const char *p = base; *p && *p != '.' && k < sizeof block - 1; p++)
        block[k++] = isgraph((unsigned char)*p) ? *p : '_';
    block[k] = '\0';
    fprintf(f, "data_%s\n#\nloop_\n", block);
    for (size_t c = 0; c < sizeof columns / sizeof columns[0]; c++)
        fprintf(f, "_atom_site.%s\n", columns[c]);
    *out = w;
    return MM_OK;
}

/* One _atom_site row; MM_EINVAL when an id cannot be written. */
static int write_row(mm_cif_writer *w, const mm_atom *a, const double *xyz, double b, mm_err *err)
{
    char line[512], num[160], *p = line;
    char alt[2] = {a->altloc && a->altloc != ' ' ? a->altloc : '\0', '\0'};
    char ins[2] = {a->icode && a->icode != ' ' ? a->icode : '\0', '\0'};
    int polymer = mm_mol_is_polymer_residue(a->resname);
    p += snprintf(p, 32, "%s %ld ", a->hetatm ? "HETATM" : "ATOM", ++w->id);
    if (!(p = put_value(p, a->element)) || !(p = put_value(p, a->name)) ||
        !(p = put_value(p, alt)) || !(p = put_value(p, a->resname)) ||
        !(p = put_value(p, a->chain)))
        goto bad;
    if (polymer)
        p += snprintf(p, 16, "%d ", a->resseq);
    else
        p = put_value(p, "");
    if (!(p = put_value(p, ins)))
        goto bad;
    for (int d = 0; d < 3; d++)
        if (!isfinite(xyz[d]))
            return mm_err_set(err, MM_EINVAL, "atom %s %s %d: coordinate is not finite",
                              a->name, a->resname, a->resseq);
    snprintf(num, sizeof num, "%.3f %.3f %.3f %.2f %.2f %d %d ", xyz[0], xyz[1], xyz[2],
             a->occupancy, b, a->charge, a->resseq);
    memcpy(p, num, strlen(num));
    p += strlen(num);
    if (!(p = put_value(p, a->resname)) || !(p = put_value(p, a->chain)) ||
        !(p = put_value(p, a->name)))
        goto bad;
    p += snprintf(p, 16, "%d\n", w->model);
    fwrite(line, 1, (size_t)(p - line), w->f);
    return MM_OK;
bad:
    return mm_err_set(err, MM_EINVAL, "atom %s %s %d: an id holds both kinds of closing quote and "
                      "cannot be written as a CIF value", a->name, a->resname, a->resseq);
}

int mm_cif_write_model(mm_cif_writer *w, const double *xyz, const double *bfactor, mm_err *err)
{
    w->model++;
    for (size_t i = 0; i < w->natoms; i++) {
        const mm_atom *a = &w->atoms[i];
        int rc = write_row(w, a, xyz ? xyz + 3 * i : a->xyz, bfactor ? bfactor[i] : a->bfactor, err);
        if (rc)
            return rc;
    }
    if (ferror(w->f))
        return mm_err_set(err, MM_EIO, "write error");
    return MM_OK;
}

int mm_cif_write_end(mm_cif_writer *w, mm_err *err)
{
    if (!w)
        return MM_OK;
    fprintf(w->f, "#\n");
    int bad = ferror(w->f);
    free(w);
    return bad ? mm_err_set(err, MM_EIO, "write error") : MM_OK;
}

int mm_cif_write(FILE *f, const char *name, const mm_atom *atoms, size_t natoms,
                 const double *xyz, const double *bfactor, size_t nframes, mm_err *err)
{
    mm_cif_writer *w = NULL;
    int rc = mm_cif_write_begin(f, name, atoms, natoms, &w, err);
    for (size_t k = 0; !rc && k < nframes; k++)
        rc = mm_cif_write_model(w, xyz ? xyz + 3 * k * natoms : NULL,
                                bfactor ? bfactor + k * natoms : NULL, err);
    if (rc) {
        free(w);
        return rc;
    }
    return mm_cif_write_end(w, err);
}

int mm_cif_sniff(const char *data, size_t len)
{
    size_t i = 0;
    while (i < len) {
        while (i < len && isspace((unsigned char)data[i]))
            i++;
        if (i < len && data[i] == '#') {
            while (i < len && data[i] != '\n')
                i++;
            continue;
        }
        return len - i >= 5 && strncasecmp(data + i, "data_", 5) == 0;
    }
    return 0;
}

/* The gzip stream of mm_cif_gzip_open: deflate in front of the caller's
 * FILE.  The header zlib writes has no name and no time, so the same text
 * gives the same bytes. */
typedef struct gz_cookie {
    FILE *dst;
    z_stream z;
    int failed;
} gz_cookie;

static int gz_pump(gz_cookie *c, int flush)
{
    unsigned char buf[1 << 15];
    int zr;
    do {
        c->z.next_out = buf;
        c->z.avail_out = sizeof buf;
        zr = deflate(&c->z, flush);
        size_t n = sizeof buf - c->z.avail_out;
        if (zr == Z_STREAM_ERROR || (n && fwrite(buf, 1, n, c->dst) != n))
            return -1;
    } while (c->z.avail_out == 0 || (flush == Z_FINISH && zr != Z_STREAM_END));
    return 0;
}

static ssize_t gz_write(void *cookie, const char *buf, size_t n)
{
    gz_cookie *c = cookie;
    c->z.next_in = (unsigned char *)(uintptr_t)buf;
    c->z.avail_in = (uInt)n;
    if (c->failed || gz_pump(c, Z_NO_FLUSH)) {
        c->failed = 1;
        return 0;
    }
    return (ssize_t)n;
}

static int gz_close(void *cookie)
{
    gz_cookie *c = cookie;
    c->z.avail_in = 0;
    int bad = c->failed || gz_pump(c, Z_FINISH) || ferror(c->dst);
    deflateEnd(&c->z);
    free(c);
    return bad ? EOF : 0;
}

int mm_cif_gzip_open(FILE *f, FILE **out, mm_err *err)
{
    gz_cookie *c = calloc(1, sizeof *c);
    if (!c)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    c->dst = f;
    if (deflateInit2(&c->z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
        free(c);
        return mm_err_set(err, MM_ENOMEM, "out of memory (zlib)");
    }
    cookie_io_functions_t io = {NULL, gz_write, NULL, gz_close};
    FILE *g = fopencookie(c, "w", io);
    if (!g) {
        deflateEnd(&c->z);
        free(c);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    setvbuf(g, NULL, _IOFBF, 1 << 16);
    *out = g;
    return MM_OK;
}

int mm_cif_path(const char *path, int *gz)
{
    size_t n = path ? strlen(path) : 0;
    int z = n > 3 && !strcasecmp(path + n - 3, ".gz");
    if (z)
        n -= 3;
    if (gz)
        *gz = z;
    return (n > 4 && !strncasecmp(path + n - 4, ".cif", 4)) ||
           (n > 6 && !strncasecmp(path + n - 6, ".mmcif", 6));
}
