#include "formats/trr.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#include "core/alloc.h"
#include "formats/xdr.h"

#define TRR_MAGIC 1993
#define TRR_MAX_HEADER 160

/* Where one frame's parts are: offsets from the frame start, 0 when absent. */
typedef struct {
    off_t pos;
    uint16_t header;   /* bytes of the header */
    uint8_t flags;     /* MM_TRR_* */
} trr_frame;

struct mm_trr {
    FILE *f;
    char *path;
    size_t natoms, nframes;
    off_t size;
    trr_frame *frames;
    int truncated;
    char warning[256];
    unsigned char *buf;   /* one block of 3 * natoms reals */
};

/* The header's sizes, in file order. */
enum { IR, E, BOX, VIR, PRES, TOP, SYM, X, V, F, NATOMS, STEP, NRE, NINTS };

typedef struct {
    int32_t v[NINTS];
    int real;          /* 4 or 8 */
    size_t header;
    double time;
} trr_header;

static double be_real(const unsigned char *p, int real)
{
    if (real == 4) {
        uint32_t u = mm_xdr_u32(p);
        float v;
        memcpy(&v, &u, 4);
        return v;
    }
    uint64_t u = (uint64_t)mm_xdr_u32(p) << 32 | mm_xdr_u32(p + 4);
    double v;
    memcpy(&v, &u, 8);
    return v;
}

static int bad(const mm_trr *t, size_t k, off_t pos, const char *what, mm_err *err)
{
    return mm_err_set(err, MM_EPARSE, "%s: frame %zu (byte %lld): %s", t->path, k + 1,
                      (long long)pos, what);
}

/* The real size from the first block present; every block must agree. */
static int real_size(const trr_header *h)
{
    static const int blocks[] = {BOX, VIR, PRES, X, V, F};
    int real = 0;
    for (int i = 0; i < 6; i++) {
        int64_t s = h->v[blocks[i]], per = blocks[i] < X ? 9 : 3 * (int64_t)h->v[NATOMS];
        if (s == 0)
            continue;
        int r = s == 4 * per ? 4 : s == 8 * per ? 8 : 0;
        if (r == 0 || (real && r != real))
            return 0;
        real = r;
    }
    return real;
}

/* Parses the header in b (got bytes, read at pos) into h; *cut = 1 when
 * the file ends inside it. */
static int parse_header(const mm_trr *t, size_t k, off_t pos, const unsigned char *b, size_t got,
                        trr_header *h, int *cut, mm_err *err)
{
    *cut = 0;
    if (got >= 4 && mm_xdr_i32(b) != TRR_MAGIC)
        return k == 0 ? mm_err_set(err, MM_EPARSE, "%s: not a TRR file (no magic number 1993 at "
                                   "the start)", t->path)
                      : bad(t, k, pos, "no TRR magic number (corrupt file)", err);
    if (got < 12) {
        *cut = 1;
        return MM_OK;
    }
    uint32_t len = mm_xdr_u32(b + 8);
    if (len > 64)
        return bad(t, k, pos, "the version string is not plausible", err);
    size_t at = 12 + ((len + 3) & ~3u);
    if (got < at + 4 * NINTS + 16) {
        *cut = got < TRR_MAX_HEADER;
        return *cut ? MM_OK : bad(t, k, pos, "the header is cut short", err);
    }
    for (int i = 0; i < NINTS; i++)
        h->v[i] = mm_xdr_i32(b + at + 4 * i);
    if (h->v[NATOMS] <= 0 || h->v[NATOMS] > INT32_MAX / 24)
        return bad(t, k, pos, "the atom count is not valid", err);
    if (h->v[IR] || h->v[E] || h->v[TOP] || h->v[SYM])
        return mm_err_set(err, MM_EUNSUP, "%s: frame %zu (byte %lld): holds input-record, "
                          "energy, topology or symmetry blocks, which are not supported",
                          t->path, k + 1, (long long)pos);
    if (!(h->real = real_size(h)))
        return bad(t, k, pos, "the block sizes do not match the atom count in single or double "
                   "precision", err);
    at += 4 * NINTS;
    h->time = be_real(b + at, h->real);
    h->header = at + 2 * (size_t)h->real;
    return MM_OK;
}

static int64_t frame_bytes(const trr_header *h)
{
    return (int64_t)h->header + h->v[BOX] + h->v[VIR] + h->v[PRES] + h->v[X] + h->v[V] + h->v[F];
}

static int frame_flags(const trr_header *h)
{
    return (h->v[BOX] ? MM_TRR_BOX : 0) | (h->v[X] ? MM_TRR_X : 0) | (h->v[V] ? MM_TRR_V : 0)
           | (h->v[F] ? MM_TRR_F : 0) | (h->real == 8 ? MM_TRR_DOUBLE : 0);
}

static int read_header(mm_trr *t, size_t k, off_t pos, off_t size, trr_header *h, int *cut,
                       mm_err *err)
{
    unsigned char b[TRR_MAX_HEADER];
    if (fseeko(t->f, pos, SEEK_SET) != 0)
        return mm_err_set(err, MM_EIO, "%s: cannot seek to frame %zu", t->path, k + 1);
    size_t got = fread(b, 1, sizeof b, t->f);
    int rc = parse_header(t, k, pos, b, got, h, cut, err);
    if (rc || *cut)
        return rc;
    if (k == 0)
        t->natoms = (size_t)h->v[NATOMS];
    else if ((size_t)h->v[NATOMS] != t->natoms)
        return mm_err_set(err, MM_EPARSE, "%s: frame %zu (byte %lld) has %d atoms, frame 1 has "
                          "%zu", t->path, k + 1, (long long)pos, (int)h->v[NATOMS], t->natoms);
    *cut = pos + frame_bytes(h) > size;
    return MM_OK;
}

static int push_frame(mm_trr *t, size_t *cap, const trr_frame *fr, mm_err *err)
{
    if (t->nframes == *cap) {
        size_t nc = *cap ? 2 * *cap : 64;
        trr_frame *nf = mm_realloc_array(t->frames, nc, sizeof *nf);
        if (!nf)
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        t->frames = nf;
        *cap = nc;
    }
    t->frames[t->nframes++] = *fr;
    return MM_OK;
}

static int build_index(mm_trr *t, off_t size, mm_err *err)
{
    size_t cap = 0;
    off_t pos = 0;
    int rc, any_x = 0;
    while (pos < size) {
        trr_header h;
        int cut;
        if ((rc = read_header(t, t->nframes, pos, size, &h, &cut, err)))
            return rc;
        if (cut) {
            t->truncated = 1;
            snprintf(t->warning, sizeof t->warning, "the last frame (%zu, at byte %lld) is cut "
                     "short and left out", t->nframes + 1, (long long)pos);
            break;
        }
        trr_frame fr = {pos, (uint16_t)h.header, (uint8_t)frame_flags(&h)};
        if ((rc = push_frame(t, &cap, &fr, err)))
            return rc;
        any_x |= h.v[X] != 0;
        pos += frame_bytes(&h);
    }
    if (t->nframes == 0)
        return mm_err_set(err, MM_EEMPTY, "%s: no complete frame", t->path);
    if (!any_x)
        return mm_err_set(err, MM_EEMPTY, "%s: no frame holds coordinates (only velocities, "
                          "forces or boxes)", t->path);
    return MM_OK;
}

int mm_trr_open(const char *path, mm_trr **out, mm_err *err)
{
    off_t size;
    mm_trr *t = calloc(1, sizeof *t);
    int rc;
    if (!t || !(t->path = strdup(path))) {
        free(t);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    if ((rc = mm_xdr_open(path, &t->f, &size, err)))
        goto fail;
    t->size = size;
    if ((rc = build_index(t, size, err)))
        goto fail;
    /* A frame with coordinates exists, so 3 * natoms reals fit in the file:
     * this buffer is bounded by the file's size. */
    if (!(t->buf = mm_alloc_array(t->natoms, 3 * 8))) {
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
        goto fail;
    }
    *out = t;
    return MM_OK;
fail:
    mm_trr_close(t);
    return rc;
}

size_t mm_trr_natoms(const mm_trr *t) { return t->natoms; }
size_t mm_trr_nframes(const mm_trr *t) { return t->nframes; }
int mm_trr_truncated(const mm_trr *t) { return t->truncated; }
const char *mm_trr_warning(const mm_trr *t) { return t->warning[0] ? t->warning : NULL; }

int mm_trr_frame_flags(const mm_trr *t, size_t k)
{
    return k < t->nframes ? t->frames[k].flags : 0;
}

/* Reads n reals at the current position, scaled, into out. */
static int read_block(mm_trr *t, size_t k, int real, size_t n, double scale, double *out,
                      mm_err *err)
{
    if (fread(t->buf, (size_t)real, n, t->f) != n)
        return mm_err_set(err, MM_EIO, "%s: cannot read frame %zu", t->path, k + 1);
    for (size_t i = 0; i < n; i++) {
        double v = be_real(t->buf + (size_t)real * i, real);
        if (!isfinite(v))
            return bad(t, k, t->frames[k].pos, "a value is not finite", err);
        out[i] = v * scale;
    }
    return MM_OK;
}

static int skip_or_read(mm_trr *t, size_t k, int real, int has, size_t n, double scale,
                        double *out, mm_err *err)
{
    if (!has)
        return MM_OK;
    if (!out)
        return fseeko(t->f, (off_t)(n * (size_t)real), SEEK_CUR) == 0
                   ? MM_OK : mm_err_set(err, MM_EIO, "%s: cannot read frame %zu", t->path, k + 1);
    return read_block(t, k, real, n, scale, out, err);
}

static int check_wanted(const mm_trr *t, size_t k, int flags, const double *xyz,
                        const double *v, const double *f, mm_err *err)
{
    const char *miss = xyz && !(flags & MM_TRR_X) ? "coordinates"
                       : v && !(flags & MM_TRR_V) ? "velocities"
                       : f && !(flags & MM_TRR_F) ? "forces" : NULL;
    if (miss)
        return mm_err_set(err, MM_EINVAL, "%s: frame %zu holds no %s", t->path, k + 1, miss);
    return MM_OK;
}

int mm_trr_read_frame(mm_trr *t, size_t k, double *xyz, double *v, double *f,
                      mm_traj_meta *meta, mm_err *err)
{
    if (k >= t->nframes)
        return mm_err_set(err, MM_EINVAL, "%s: no frame %zu (the file has %zu)", t->path, k + 1,
                          t->nframes);
    trr_header h;
    int cut, rc;
    const trr_frame *fr = &t->frames[k];
    if ((rc = check_wanted(t, k, fr->flags, xyz, v, f, err))
        || (rc = read_header(t, k, fr->pos, t->size, &h, &cut, err)))
        return rc;
    if (cut || h.header != fr->header || frame_flags(&h) != fr->flags)
        return bad(t, k, fr->pos, "the header changed since the file was opened", err);
    double box[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    size_t n3 = 3 * t->natoms;
    if (fseeko(t->f, fr->pos + (off_t)h.header, SEEK_SET) != 0)
        return mm_err_set(err, MM_EIO, "%s: cannot seek to frame %zu", t->path, k + 1);
    if ((rc = skip_or_read(t, k, h.real, h.v[BOX] != 0, 9, 10.0, box, err))
        || (rc = skip_or_read(t, k, h.real, h.v[VIR] != 0, 9, 1.0, NULL, err))
        || (rc = skip_or_read(t, k, h.real, h.v[PRES] != 0, 9, 1.0, NULL, err))
        || (rc = skip_or_read(t, k, h.real, h.v[X] != 0, n3, 10.0, xyz, err))
        || (rc = skip_or_read(t, k, h.real, h.v[V] != 0, n3, 10.0, v, err))
        || (rc = skip_or_read(t, k, h.real, h.v[F] != 0, n3, 0.1, f, err)))
        return rc;
    if (meta) {
        meta->step = h.v[STEP];
        meta->time_ps = h.time;
        memcpy(meta->box, box, sizeof box);
        meta->has_cell = mm_traj_cell_from_box(box, meta->cell);
    }
    return MM_OK;
}

void mm_trr_close(mm_trr *t)
{
    if (!t)
        return;
    if (t->f)
        fclose(t->f);
    free(t->path);
    free(t->frames);
    free(t->buf);
    free(t);
}
