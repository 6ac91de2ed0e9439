#include "formats/dcd.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "core/alloc.h"

#define MAX_DCD_ATOMS 100000000L

struct mm_dcd {
    FILE *f;
    char *path;
    int swap;
    int charmm, has_cell, four_d;
    long header_frames;
    long istart, nsavc;  /* first step and steps between frames */
    double delta;        /* the integration time step, AKMA units */
    size_t natoms, nframes;
    int truncated;
    char warning[256];  /* what the body says against the header, or "" */
    off_t header_size, frame_size;
    float *buf;
};

static uint32_t bswap32(uint32_t v)
{
    return (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
}

static uint64_t bswap64(uint64_t v)
{
    return ((uint64_t)bswap32((uint32_t)v) << 32) | bswap32((uint32_t)(v >> 32));
}

static int32_t get_i32(const mm_dcd *d, const unsigned char *p)
{
    uint32_t v;
    memcpy(&v, p, 4);
    return (int32_t)(d->swap ? bswap32(v) : v);
}

static int fail(const mm_dcd *d, int code, const char *what, mm_err *err)
{
    return mm_err_set(err, code, "%s: %s", d->path, what);
}

/* Reads one Fortran record (length marker, data, same marker) into buf of
 * capacity cap; stores the length in *len. */
static int read_record(mm_dcd *d, unsigned char *buf, size_t cap, size_t *len, mm_err *err)
{
    unsigned char m[4], e[4];
    if (fread(m, 1, 4, d->f) != 4)
        return fail(d, MM_EPARSE, "header ends early (not a complete DCD file)", err);
    int32_t n = get_i32(d, m);
    if (n < 0 || (size_t)n > cap)
        return fail(d, MM_EPARSE, "bad record length in the header", err);
    if (fread(buf, 1, (size_t)n, d->f) != (size_t)n || fread(e, 1, 4, d->f) != 4
        || get_i32(d, e) != n)
        return fail(d, MM_EPARSE, "header record is cut short or its end marker is wrong", err);
    *len = (size_t)n;
    return MM_OK;
}

static int read_main_header(mm_dcd *d, mm_err *err)
{
    unsigned char h[84];
    uint32_t first;
    size_t len;
    if (fread(&first, 1, 4, d->f) != 4)
        return fail(d, MM_EPARSE, "too short to be a DCD file", err);
    if (first == 84)
        d->swap = 0;
    else if (bswap32(first) == 84)
        d->swap = 1;
    else
        return fail(d, MM_EPARSE, "not a DCD file (the first record is not 84 bytes)", err);
    rewind(d->f);
    if (read_record(d, h, sizeof h, &len, err))
        return MM_EPARSE;
    if (len != 84 || memcmp(h, "CORD", 4) != 0)
        return fail(d, MM_EPARSE, "not a DCD coordinate file (no CORD tag)", err);
    int32_t ic[20];
    for (int i = 0; i < 20; i++)
        ic[i] = get_i32(d, h + 4 + 4 * i);
    d->header_frames = ic[0];
    d->istart = ic[1];
    d->nsavc = ic[2];
    if (ic[19] != 0) {
        float f;
        uint32_t bits = (uint32_t)ic[9];
        memcpy(&f, &bits, 4);
        d->delta = f;
    } else {
        /* X-PLOR keeps the time step as a double in ICNTRL(10-11). */
        uint64_t bits;
        memcpy(&bits, h + 40, 8);
        if (d->swap)
            bits = bswap64(bits);
        memcpy(&d->delta, &bits, 8);
    }
    if (!isfinite(d->delta))
        d->delta = 0;
    d->charmm = ic[19] != 0;
    d->has_cell = d->charmm && ic[10] != 0;
    d->four_d = d->charmm && ic[11] != 0;
    if (ic[8] > 0)
        return mm_err_set(err, MM_EUNSUP, "%s: has %d fixed atoms (NAMNF); trajectories with fixed "
                          "atoms are not supported", d->path, (int)ic[8]);
    return MM_OK;
}

static int read_title_and_atoms(mm_dcd *d, mm_err *err)
{
    unsigned char *buf = mm_alloc_array(1 << 20, 1);
    size_t len;
    if (!buf)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    int rc = read_record(d, buf, 1 << 20, &len, err);
    if (!rc && len < 4)
        rc = fail(d, MM_EPARSE, "title record is too short", err);
    if (!rc)
        rc = read_record(d, buf, 1 << 20, &len, err);
    if (!rc && len != 4)
        rc = fail(d, MM_EPARSE, "atom-count record is not 4 bytes", err);
    if (!rc) {
        int32_t n = get_i32(d, buf);
        if (n <= 0 || n > MAX_DCD_ATOMS)
            rc = fail(d, MM_EPARSE, "atom count in the header is not plausible", err);
        else
            d->natoms = (size_t)n;
    }
    free(buf);
    return rc;
}

/* Record r of a frame: the cell record (48 bytes) comes first when the
 * header announces cells, then x, y, z (and the 4th dimension) of 4 bytes
 * per atom. */
static int frame_records(const mm_dcd *d)
{
    return (d->has_cell ? 1 : 0) + (d->four_d ? 4 : 3);
}

static int32_t record_bytes(const mm_dcd *d, int r)
{
    return d->has_cell && r == 0 ? 48 : (int32_t)(4 * d->natoms);
}

static const char *layout(const mm_dcd *d)
{
    return d->has_cell ? (d->four_d ? "unit cell, 4 dimensions" : "unit cell, 3 dimensions")
                       : (d->four_d ? "no unit cell, 4 dimensions" : "no unit cell, 3 dimensions");
}

/* Walks the records of the frame starting at pos as the header lays them
 * out.  Returns MM_OK with *cut = 0 for a whole frame; with *cut = 1 when
 * the file ends inside one of its records (a trajectory cut short while
 * being written); an error when a marker disagrees with the header or the
 * file ends between two records of the frame (then the header's cell or
 * 4-D flag cannot be right). */
static int walk_frame(mm_dcd *d, off_t pos, off_t size, size_t k, int *cut, mm_err *err)
{
    *cut = 0;
    for (int r = 0; r < frame_records(d); r++) {
        unsigned char m[4], e[4];
        int32_t want = record_bytes(d, r);
        if (r > 0 && pos == size)
            return mm_err_set(err, MM_EPARSE, "%s: frame %zu ends after %d of its %d records: the "
                              "header's layout (%s) does not match the body", d->path, k + 1, r,
                              frame_records(d), layout(d));
        if (pos + 8 + want > size) {
            *cut = 1;
            return MM_OK;
        }
        if (fseeko(d->f, pos, SEEK_SET) != 0 || fread(m, 1, 4, d->f) != 4
            || fseeko(d->f, pos + 4 + want, SEEK_SET) != 0 || fread(e, 1, 4, d->f) != 4)
            return mm_err_set(err, MM_EIO, "%s: cannot read frame %zu", d->path, k + 1);
        if (get_i32(d, m) != want || get_i32(d, e) != want)
            return mm_err_set(err, MM_EPARSE, "%s: frame %zu, record %d holds %d bytes where the "
                              "header's layout (%zu atoms, %s) has %d", d->path, k + 1, r + 1,
                              (int)get_i32(d, m), d->natoms, layout(d), (int)want);
        pos += 8 + want;
    }
    return MM_OK;
}

/* Checks the body against the header: the first and the last whole frame
 * have the records the header announces, and what follows them is a frame
 * cut inside a record.  A cut frame and a frame count in the header other
 * than the file's are warnings (mm_dcd_warning); the rest are errors. */
static int check_body(mm_dcd *d, off_t size, mm_err *err)
{
    off_t body = size - d->header_size;
    int cut;
    d->nframes = body > 0 ? (size_t)(body / d->frame_size) : 0;
    if (d->nframes == 0 && body > 0 && walk_frame(d, d->header_size, size, 0, &cut, err))
        return MM_EPARSE;
    if (d->nframes == 0)
        return mm_err_set(err, MM_EEMPTY, "%s: no complete frame", d->path);
    size_t last = d->nframes - 1;
    off_t tail = d->header_size + (off_t)d->nframes * d->frame_size;
    if (walk_frame(d, d->header_size, size, 0, &cut, err)
        || walk_frame(d, d->header_size + (off_t)last * d->frame_size, size, last, &cut, err)
        || (tail < size && walk_frame(d, tail, size, d->nframes, &cut, err)))
        return MM_EPARSE;
    d->truncated = tail < size;
    size_t n = 0;
    if (d->truncated)
        n += (size_t)snprintf(d->warning, sizeof d->warning, "the last frame is cut short (%lld "
                              "of %lld bytes) and left out", (long long)(size - tail),
                              (long long)d->frame_size);
    if (d->header_frames != (long)d->nframes)
        snprintf(d->warning + n, sizeof d->warning - n, "%sthe header claims %ld frames, the file "
                 "holds %zu", n ? "; " : "", d->header_frames, d->nframes);
    return MM_OK;
}

int mm_dcd_open(const char *path, mm_dcd **out, mm_err *err)
{
    struct stat st;
    mm_dcd *d = calloc(1, sizeof *d);
    int rc;
    if (!d || !(d->path = strdup(path))) {
        free(d);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    if (!(d->f = fopen(path, "rb"))) {
        rc = mm_err_set(err, MM_EIO, "%s: cannot open: %s", path, strerror(errno));
        goto fail;
    }
    if (fstat(fileno(d->f), &st) == 0 && S_ISDIR(st.st_mode)) {
        rc = mm_err_set(err, MM_EIO, "%s: is a directory, not a trajectory", path);
        goto fail;
    }
    if ((rc = read_main_header(d, err)) || (rc = read_title_and_atoms(d, err)))
        goto fail;
    d->header_size = ftello(d->f);
    off_t coords = 3 * (8 + 4 * (off_t)d->natoms);
    d->frame_size = coords + (d->has_cell ? 56 : 0) + (d->four_d ? 8 + 4 * (off_t)d->natoms : 0);
    if ((rc = check_body(d, st.st_size, err)))
        goto fail;
    if (!(d->buf = mm_alloc_array(d->natoms, sizeof *d->buf))) {
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        goto fail;
    }
    *out = d;
    return MM_OK;
fail:
    mm_dcd_close(d);
    return rc;
}

size_t mm_dcd_natoms(const mm_dcd *d) { return d->natoms; }
size_t mm_dcd_nframes(const mm_dcd *d) { return d->nframes; }
long mm_dcd_header_frames(const mm_dcd *d) { return d->header_frames; }
int mm_dcd_has_cell(const mm_dcd *d) { return d->has_cell; }

/* One AKMA time unit in ps (CHARMM's sqrt(Å² amu / (kcal/mol))). */
#define AKMA_PS 0.04888821

int mm_dcd_timing(const mm_dcd *d, long *istart, long *nsavc, double *dt_ps)
{
    if (d->nsavc <= 0 || !(d->delta > 0))
        return 0;
    *istart = d->istart;
    *nsavc = d->nsavc;
    *dt_ps = d->delta * AKMA_PS;
    return 1;
}
int mm_dcd_truncated(const mm_dcd *d) { return d->truncated; }
const char *mm_dcd_warning(const mm_dcd *d) { return d->warning[0] ? d->warning : NULL; }

/* One frame record of n values, its markers checked; floats or doubles. */
static int read_values(mm_dcd *d, size_t k, void *dst, size_t size, size_t n, mm_err *err)
{
    unsigned char m[4], e[4];
    if (fread(m, 1, 4, d->f) != 4 || (size_t)get_i32(d, m) != size * n
        || fread(dst, size, n, d->f) != n || fread(e, 1, 4, d->f) != 4
        || get_i32(d, e) != get_i32(d, m))
        return mm_err_set(err, MM_EPARSE, "%s: frame %zu: record markers are wrong (corrupt file)",
                          d->path, k + 1);
    if (d->swap) {
        for (size_t i = 0; i < n; i++) {
            if (size == 4) {
                uint32_t *u = (uint32_t *)dst + i;
                *u = bswap32(*u);
            } else {
                uint64_t *u = (uint64_t *)dst + i;
                *u = bswap64(*u);
            }
        }
    }
    return MM_OK;
}

/* CHARMM stores the cell as A, gamma, B, beta, alpha, C; angles either in
 * degrees or (newer files) as cosines. */
static void cell_from_charmm(const double *c, double *cell)
{
    double ang[3] = {c[4], c[3], c[1]};
    cell[0] = c[0];
    cell[1] = c[2];
    cell[2] = c[5];
    for (int i = 0; i < 3; i++)
        cell[3 + i] = fabs(ang[i]) <= 1.0 ? acos(ang[i]) * 180.0 / M_PI : ang[i];
}

int mm_dcd_read_frame(mm_dcd *d, size_t k, double *xyz, double *cell, mm_err *err)
{
    if (k >= d->nframes)
        return mm_err_set(err, MM_EINVAL, "%s: no frame %zu (the file has %zu)", d->path, k + 1,
                          d->nframes);
    if (fseeko(d->f, d->header_size + (off_t)k * d->frame_size, SEEK_SET) != 0)
        return mm_err_set(err, MM_EIO, "%s: cannot seek to frame %zu", d->path, k + 1);
    double c[6] = {0, 0, 0, 0, 0, 0};
    int rc = d->has_cell ? read_values(d, k, c, 8, 6, err) : MM_OK;
    if (rc)
        return rc;
    if (cell) {
        memset(cell, 0, 6 * sizeof *cell);
        if (d->has_cell)
            cell_from_charmm(c, cell);
    }
    for (int axis = 0; axis < 3; axis++) {
        if ((rc = read_values(d, k, d->buf, 4, d->natoms, err)))
            return rc;
        for (size_t i = 0; i < d->natoms; i++) {
            if (!isfinite(d->buf[i]))
                return mm_err_set(err, MM_EPARSE, "%s: frame %zu: atom %zu has a non-finite "
                                  "coordinate", d->path, k + 1, i + 1);
            xyz[3 * i + (size_t)axis] = d->buf[i];
        }
    }
    return MM_OK;
}

void mm_dcd_close(mm_dcd *d)
{
    if (!d)
        return;
    if (d->f)
        fclose(d->f);
    free(d->path);
    free(d->buf);
    free(d);
}

static void put_i32(unsigned char *p, int32_t v, int swap)
{
    uint32_t u = (uint32_t)v;
    if (swap)
        u = bswap32(u);
    memcpy(p, &u, 4);
}

/* Writes one record: marker, n values of size bytes (swapped on request),
 * marker. */
static int write_record(FILE *f, const void *data, size_t size, size_t n, int swap)
{
    unsigned char m[4];
    put_i32(m, (int32_t)(size * n), swap);
    if (fwrite(m, 1, 4, f) != 4)
        return -1;
    for (size_t i = 0; i < n; i++) {
        unsigned char v[8];
        memcpy(v, (const unsigned char *)data + i * size, size);
        if (swap && size == 4) {
            uint32_t u;
            memcpy(&u, v, 4);
            u = bswap32(u);
            memcpy(v, &u, 4);
        } else if (swap && size == 8) {
            uint64_t u;
            memcpy(&u, v, 8);
            u = bswap64(u);
            memcpy(v, &u, 8);
        }
        if (fwrite(v, 1, size, f) != size)
            return -1;
    }
    return fwrite(m, 1, 4, f) == 4 ? 0 : -1;
}

static int write_header(FILE *f, size_t natoms, size_t nframes, int cells, int swap)
{
    int32_t ic[21] = {0};
    unsigned char h[84], t[84];
    memcpy(h, "CORD", 4);
    ic[0] = (int32_t)nframes;
    ic[1] = 1;
    ic[2] = 1;
    ic[3] = (int32_t)nframes;
    ic[10] = cells ? 1 : 0;
    ic[19] = 24;
    for (int i = 0; i < 20; i++)
        put_i32(h + 4 + 4 * i, ic[i], swap);
    float delta = 1.0f;
    uint32_t bits;
    memcpy(&bits, &delta, 4);
    put_i32(h + 40, (int32_t)bits, swap);
    put_i32(t, 1, swap);
    memset(t + 4, ' ', 80);
    memcpy(t + 4, "REMARKS written by molmorph", 27);
    int32_t n = (int32_t)natoms;
    if (write_record(f, h, 1, 84, swap) || write_record(f, t, 1, 84, swap))
        return -1;
    return write_record(f, &n, 4, 1, swap);
}

int mm_dcd_write_header(FILE *f, size_t natoms, size_t nframes, int cells, int swap,
                        mm_err *err)
{
    if (natoms > INT32_MAX || nframes > INT32_MAX)
        return mm_err_set(err, MM_EINVAL, "DCD holds at most %d atoms and frames", INT32_MAX);
    if (write_header(f, natoms, nframes, cells, swap))
        return mm_err_set(err, MM_EIO, "write error");
    return MM_OK;
}

int mm_dcd_write_frame(FILE *f, size_t natoms, const double *xyz, const double *cell, int swap,
                       mm_err *err)
{
    float *v = mm_alloc_array(natoms ? natoms : 1, sizeof *v);
    int bad = !v;
    if (!v)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    if (cell) {
        double ch[6] = {cell[0], cell[5], cell[1], cell[4], cell[3], cell[2]};
        bad |= write_record(f, ch, 8, 6, swap);
    }
    for (int axis = 0; axis < 3 && !bad; axis++) {
        for (size_t i = 0; i < natoms; i++)
            v[i] = (float)xyz[3 * i + (size_t)axis];
        bad |= write_record(f, v, 4, natoms, swap);
    }
    free(v);
    return bad ? mm_err_set(err, MM_EIO, "write error") : MM_OK;
}

int mm_dcd_write_nframes(int fd, size_t nframes, int swap, mm_err *err)
{
    /* The header's first record: marker, "CORD", NSET (offset 8), ISTART,
     * NSAVC, NSTEP (offset 20). */
    unsigned char v[4];
    put_i32(v, (int32_t)nframes, swap);
    if (pwrite(fd, v, 4, 8) != 4 || pwrite(fd, v, 4, 20) != 4)
        return mm_err_set(err, MM_EIO, "write error: %s", strerror(errno));
    return MM_OK;
}

int mm_dcd_write(const char *path, size_t natoms, size_t nframes, const double *xyz,
                 const double *cells, int swap, mm_err *err)
{
    FILE *f = fopen(path, "wb");
    int rc = f ? mm_dcd_write_header(f, natoms, nframes, cells != NULL, swap, err)
               : mm_err_set(err, MM_EIO, "%s: cannot write DCD", path);
    for (size_t k = 0; k < nframes && !rc; k++)
        rc = mm_dcd_write_frame(f, natoms, xyz + 3 * k * natoms, cells ? cells + 6 * k : NULL,
                                swap, err);
    if (f && fclose(f) != 0 && !rc)
        rc = MM_EIO;
    if (rc) {
        remove(path);
        return mm_err_set(err, rc, "%s: cannot write DCD", path);
    }
    return MM_OK;
}
