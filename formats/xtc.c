#include "formats/xtc.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#include "core/alloc.h"
#include "formats/xdr.h"

/* The codec (HACKING.md, "XTC codec"): each frame stores the coordinates
 * as integers (nm x precision), the first atom of a group against the
 * frame's bounding box with the fewest bits that hold the box, and the
 * atoms after it as small differences to their predecessor; the width of
 * those differences moves up and down a table of sizes whose cube fits the
 * index's bit count. */
#define XTC_MAGIC 1995
#define XTC_HEADER 56     /* magic, natoms, step, time, box, natoms */
#define XTC_CODED_HEADER 92  /* ... precision, minint, maxint, smallidx, byte count */
#define FIRSTIDX 9
#define NMAGIC 73

static const int32_t magicints[NMAGIC] = {
    0, 0, 0, 0, 0, 0, 0, 0, 0, 8, 10, 12, 16, 20, 25, 32, 40, 50, 64, 80, 101, 128, 161, 203,
    256, 322, 406, 512, 645, 812, 1024, 1290, 1625, 2048, 2580, 3250, 4096, 5060, 6501, 8192,
    10321, 13003, 16384, 20642, 26007, 32768, 41285, 52015, 65536, 82570, 104031, 131072,
    165140, 208063, 262144, 330280, 416127, 524287, 660561, 832255, 1048576, 1321122, 1664510,
    2097152, 2642245, 3329021, 4194304, 5284491, 6658042, 8388607, 10568983, 13316085, 16777216};

struct mm_xtc {
    FILE *f;
    char *path;
    size_t natoms, nframes;
    off_t *offset;          /* nframes + 1 entries: frame starts, then the end */
    int truncated;
    char warning[256];
    unsigned char *buf;     /* the compressed bytes of one frame */
    size_t cap;
};

static float be_f32(const unsigned char *p)
{
    uint32_t u = mm_xdr_u32(p);
    float v;
    memcpy(&v, &u, 4);
    return v;
}

static void put_be32(unsigned char *p, uint32_t u)
{
    p[0] = (unsigned char)(u >> 24);
    p[1] = (unsigned char)(u >> 16);
    p[2] = (unsigned char)(u >> 8);
    p[3] = (unsigned char)u;
}

static void put_f32(unsigned char *p, float v)
{
    uint32_t u;
    memcpy(&u, &v, 4);
    put_be32(p, u);
}

/* Bits needed for the values 0 .. size (GROMACS' sizeofint). */
static int bits_of(uint64_t size)
{
    int n = 0;
    while (n < 64 && size >> n)
        n++;
    return n;
}

/* Bits of the product of three sizes, each below 2^24, so up to 72 bits
 * (GROMACS' sizeofints); the product is split at bit 32 to stay exact. */
static int bits_of_product(const uint32_t s[3])
{
    uint64_t p = (uint64_t)s[0] * s[1];
    uint64_t lo = (p & 0xffffffffu) * s[2], hi = (p >> 32) * s[2] + (lo >> 32);
    return hi ? 32 + bits_of(hi) : bits_of(lo & 0xffffffffu);
}

/* ---- reading ---------------------------------------------------------- */

/* Bits are read most significant first; reading past the end yields zeros
 * and sets over, checked by the caller. */
typedef struct {
    const unsigned char *p;
    size_t n, pos;
    uint64_t acc;
    int nacc, over;
} bitrd;

/* Refills 32 bits at a time while 4 bytes remain, then byte by byte. */
static uint32_t get_bits(bitrd *b, int n)
{
    if (b->nacc < n) {
        if (b->pos + 4 <= b->n) {
            b->acc = b->acc << 32 | mm_xdr_u32(b->p + b->pos);
            b->pos += 4;
            b->nacc += 32;
        }
        while (b->nacc < n) {
            unsigned v = 0;
            if (b->pos < b->n)
                v = b->p[b->pos];
            else
                b->over = 1;
            b->pos++;
            b->acc = b->acc << 8 | v;
            b->nacc += 8;
        }
    }
    b->nacc -= n;
    return (uint32_t)((b->acc >> b->nacc) & ((UINT64_C(1) << n) - 1));
}

/* Division by a divisor fixed for a whole frame or run: a multiply by a
 * precomputed 2^64 / d (Lemire, Kaser and Kurz, "Faster remainder by
 * direct computation", 2019), exact for 32-bit dividends, where the
 * compiler has 128-bit products; plain division elsewhere. */
typedef struct {
    uint32_t d;
    uint64_t m;   /* ceil(2^64 / d), 0 for d = 1 */
} divider;

static divider divider_of(uint32_t d)
{
    divider v = {d, d > 1 ? UINT64_MAX / d + 1 : 0};
    return v;
}

static uint32_t div32(uint32_t w, const divider *v)
{
#ifdef __SIZEOF_INT128__
    return v->d == 1 ? w : (uint32_t)(((unsigned __int128)v->m * w) >> 64);
#else
    return w / v->d;
#endif
}

/* v = (out[0] * s[1] + out[1]) * s[2] + out[2], split; 32-bit arithmetic
 * when it fits (small differences nearly always do). */
static void split3(uint64_t v, const divider dv[3], int64_t out[3])
{
    if (v <= UINT32_MAX) {
        uint32_t w = (uint32_t)v, q = div32(w, &dv[2]);
        out[2] = w - q * dv[2].d;
        uint32_t q1 = div32(q, &dv[1]);
        out[1] = q - q1 * dv[1].d;
        out[0] = q1;
        return;
    }
    out[2] = (int64_t)(v % dv[2].d);
    v /= dv[2].d;
    out[1] = (int64_t)(v % dv[1].d);
    out[0] = (int64_t)(uint32_t)(v / dv[1].d);
}

static uint32_t bswap32(uint32_t v)
{
    return (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
}

/* Three integers packed as one number of nbits bits (sent as little-endian
 * chunks of 8 bits, the last one shorter), in mixed radix s[0], s[1], s[2]
 * with the last one least significant.  Up to 64 bits, whole chunks are
 * read at once and byte-swapped. */
static void get_ints(bitrd *b, int nbits, const divider dv[3], int64_t out[3])
{
    if (nbits <= 64) {
        int nfull = (nbits - 1) / 8, rest = nbits - 8 * nfull;
        uint64_t v = 0;
        if (nfull > 4) {
            v = bswap32(get_bits(b, 32));
            v |= (uint64_t)(bswap32(get_bits(b, 8 * (nfull - 4))) >> (64 - 8 * nfull)) << 32;
        } else if (nfull > 0) {
            v = bswap32(get_bits(b, 8 * nfull)) >> (32 - 8 * nfull);
        }
        v |= (uint64_t)get_bits(b, rest) << (8 * nfull);
        split3(v, dv, out);
        return;
    }
    unsigned char bytes[12] = {0};
    int nb = 0;
    while (nbits > 8) {
        bytes[nb++] = (unsigned char)get_bits(b, 8);
        nbits -= 8;
    }
    bytes[nb++] = (unsigned char)get_bits(b, nbits);
    for (int i = 2; i > 0; i--) {
        uint64_t rem = 0;
        for (int j = nb - 1; j >= 0; j--) {
            rem = rem << 8 | bytes[j];
            bytes[j] = (unsigned char)(rem / dv[i].d);
            rem %= dv[i].d;
        }
        out[i] = (int64_t)rem;
    }
    out[0] = (int64_t)((uint32_t)bytes[0] | (uint32_t)bytes[1] << 8 | (uint32_t)bytes[2] << 16
                       | (uint32_t)bytes[3] << 24);
}

/* The state of the difference coder while a frame is decoded. */
typedef struct {
    int smallidx;
    int64_t smallnum, smaller;
    uint32_t sizesmall[3];
    divider dsmall[3];
} smallstate;

static void small_set(smallstate *s, int idx)
{
    s->smallidx = idx;
    s->smallnum = magicints[idx] / 2;
    s->sizesmall[0] = s->sizesmall[1] = s->sizesmall[2] = (uint32_t)magicints[idx];
    s->dsmall[0] = s->dsmall[1] = s->dsmall[2] = divider_of((uint32_t)magicints[idx]);
}

/* Moves the difference width one step (dir -1 or +1); 0 when the index
 * would leave the table (only a corrupt file asks that). */
static int small_step(smallstate *s, int dir)
{
    int idx = s->smallidx + dir;
    if (idx < FIRSTIDX || idx >= NMAGIC)
        return 0;
    if (dir < 0) {
        s->smallnum = s->smaller;
        s->smaller = idx > FIRSTIDX ? magicints[idx - 1] / 2 : 0;
    } else {
        s->smaller = s->smallnum;
        s->smallnum = magicints[idx] / 2;
    }
    s->smallidx = idx;
    s->sizesmall[0] = s->sizesmall[1] = s->sizesmall[2] = (uint32_t)magicints[idx];
    s->dsmall[0] = s->dsmall[1] = s->dsmall[2] = divider_of((uint32_t)magicints[idx]);
    return 1;
}

/* The parameters of one compressed frame, from its 92-byte header. */
typedef struct {
    double precision;
    int64_t minint[3];
    uint32_t sizeint[3];
    divider dint[3];
    int bitsizeint[3], bitsize, smallidx;
    size_t nbytes;
} coded;

static int frame_error(const mm_xtc *x, size_t k, const char *what, mm_err *err)
{
    return mm_err_set(err, MM_EPARSE, "%s: frame %zu (byte %lld): %s", x->path, k + 1,
                      (long long)x->offset[k], what);
}

static int parse_coded(const mm_xtc *x, size_t k, const unsigned char *h, coded *c, mm_err *err)
{
    c->precision = be_f32(h + 56);
    if (!isfinite(c->precision) || c->precision <= 0.0)
        return frame_error(x, k, "the precision is not a positive number", err);
    int big = 0;
    for (int i = 0; i < 3; i++) {
        int64_t lo = mm_xdr_i32(h + 60 + 4 * i), hi = mm_xdr_i32(h + 72 + 4 * i);
        if (hi < lo || hi - lo >= INT_MAX)
            return frame_error(x, k, "the coordinate range (minint, maxint) is not valid", err);
        c->minint[i] = lo;
        c->sizeint[i] = (uint32_t)(hi - lo + 1);
        big |= c->sizeint[i] > 0xffffff;
    }
    for (int i = 0; i < 3; i++) {
        c->bitsizeint[i] = big ? bits_of(c->sizeint[i]) : 0;
        c->dint[i] = divider_of(c->sizeint[i]);
    }
    c->bitsize = big ? 0 : bits_of_product(c->sizeint);
    c->smallidx = mm_xdr_i32(h + 84);
    if (c->smallidx < FIRSTIDX || c->smallidx >= NMAGIC)
        return frame_error(x, k, "the small-difference index is out of range", err);
    c->nbytes = mm_xdr_u32(h + 88);
    if ((uint64_t)c->nbytes * 4 < x->natoms)
        return frame_error(x, k, "the compressed data is too short for the atom count", err);
    return MM_OK;
}

static void put_atom(double *xyz, size_t i, const int64_t *v, double scale)
{
    for (int k = 0; k < 3; k++)
        xyz[3 * i + (size_t)k] = (double)v[k] * scale;
}

/* One group: an atom against the box, then a run of small differences. */
static int decode_group(bitrd *b, const coded *c, smallstate *s, int *run, double *xyz,
                        size_t *i, size_t n, double scale)
{
    int64_t prev[3], cur[3];
    if (c->bitsize == 0)
        for (int k = 0; k < 3; k++)
            prev[k] = get_bits(b, c->bitsizeint[k]);
    else
        get_ints(b, c->bitsize, c->dint, prev);
    for (int k = 0; k < 3; k++)
        prev[k] += c->minint[k];
    int dir = 0;
    if (get_bits(b, 1)) {
        *run = (int)get_bits(b, 5);
        dir = *run % 3 - 1;
        *run -= *run % 3;
    }
    if (*i + 1 + (size_t)(*run / 3) > n)
        return 0;
    if (*run == 0)
        put_atom(xyz, (*i)++, prev, scale);
    for (int r = 0; r < *run; r += 3) {
        get_ints(b, s->smallidx, s->dsmall, cur);
        for (int k = 0; k < 3; k++)
            cur[k] += prev[k] - s->smallnum;
        if (r == 0) {
            /* The writer put the second atom first (water's O-H pairs code
             * better that way); undo the swap. */
            put_atom(xyz, (*i)++, cur, scale);
            put_atom(xyz, (*i)++, prev, scale);
            memcpy(prev, cur, sizeof prev);
        } else {
            put_atom(xyz, (*i)++, cur, scale);
            memcpy(prev, cur, sizeof prev);
        }
    }
    return dir == 0 || small_step(s, dir);
}

static int decode(const mm_xtc *x, size_t k, const coded *c, double *xyz, mm_err *err)
{
    bitrd b = {x->buf, c->nbytes, 0, 0, 0, 0};
    smallstate s;
    small_set(&s, c->smallidx);
    s.smaller = magicints[c->smallidx - 1 > FIRSTIDX ? c->smallidx - 1 : FIRSTIDX] / 2;
    int run = 0;
    double scale = 10.0 / c->precision;
    for (size_t i = 0; i < x->natoms;) {
        if (!decode_group(&b, c, &s, &run, xyz, &i, x->natoms, scale))
            return frame_error(x, k, "the compressed data is corrupt (a run passes the atom "
                               "count or the difference width leaves its table)", err);
        if (b.over)
            return frame_error(x, k, "the compressed data ends before the last atom", err);
    }
    return MM_OK;
}

/* Reads up to len bytes at pos; returns how many. */
static size_t read_at(mm_xtc *x, off_t pos, unsigned char *dst, size_t len)
{
    if (fseeko(x->f, pos, SEEK_SET) != 0)
        return 0;
    return fread(dst, 1, len, x->f);
}

/* The size of the frame at pos from its header alone (0 with *cut = 1 when
 * the file ends inside it). */
static int frame_size(mm_xtc *x, size_t k, off_t pos, off_t size, off_t *fsize, int *cut,
                      mm_err *err)
{
    unsigned char h[XTC_CODED_HEADER];
    size_t got = read_at(x, pos, h, sizeof h);
    *cut = 0;
    if (got >= 4 && mm_xdr_i32(h) != XTC_MAGIC)
        return k == 0 ? mm_err_set(err, MM_EPARSE, "%s: not an XTC file (no magic number 1995 "
                                   "at the start)", x->path)
                      : mm_err_set(err, MM_EPARSE, "%s: frame %zu (byte %lld): no XTC magic "
                                   "number (corrupt file)", x->path, k + 1, (long long)pos);
    if (got < XTC_HEADER) {
        *cut = 1;
        return MM_OK;
    }
    int32_t n = mm_xdr_i32(h + 4);
    if (n <= 0 || mm_xdr_i32(h + 52) != n)
        return mm_err_set(err, MM_EPARSE, "%s: frame %zu (byte %lld): the atom count is not "
                          "valid", x->path, k + 1, (long long)pos);
    if (k == 0)
        x->natoms = (size_t)n;
    else if ((size_t)n != x->natoms)
        return mm_err_set(err, MM_EPARSE, "%s: frame %zu (byte %lld) has %d atoms, frame 1 has "
                          "%zu", x->path, k + 1, (long long)pos, (int)n, x->natoms);
    if (n <= 9) {
        *fsize = XTC_HEADER + 12 * (off_t)n;
    } else if (got < XTC_CODED_HEADER) {
        *cut = 1;
        return MM_OK;
    } else if ((uint64_t)mm_xdr_u32(h + 88) * 4 < (uint64_t)n) {
        /* Every atom takes at least 2 bits, so the atom count (and what a
         * caller allocates for it) stays bounded by the file's size. */
        return mm_err_set(err, MM_EPARSE, "%s: frame %zu (byte %lld): %d atoms cannot fit in "
                          "%u bytes of compressed data", x->path, k + 1, (long long)pos, (int)n,
                          (unsigned)mm_xdr_u32(h + 88));
    } else {
        *fsize = XTC_CODED_HEADER + (((off_t)mm_xdr_u32(h + 88) + 3) & ~(off_t)3);
    }
    *cut = pos + *fsize > size;
    return MM_OK;
}

static int push_offset(mm_xtc *x, size_t *cap, off_t pos, mm_err *err)
{
    if (x->nframes + 1 >= *cap) {
        size_t nc = *cap ? 2 * *cap : 64;
        off_t *no = mm_realloc_array(x->offset, nc, sizeof *no);
        if (!no)
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        x->offset = no;
        *cap = nc;
    }
    x->offset[x->nframes] = pos;
    return MM_OK;
}

/* One pass over the file: each frame's header gives its size, so the next
 * frame's offset follows without decompressing anything. */
static int build_index(mm_xtc *x, off_t size, mm_err *err)
{
    size_t cap = 0;
    off_t pos = 0;
    int rc;
    while (pos < size) {
        off_t fsize = 0;
        int cut;
        if ((rc = push_offset(x, &cap, pos, err))
            || (rc = frame_size(x, x->nframes, pos, size, &fsize, &cut, err)))
            return rc;
        if (cut) {
            x->truncated = 1;
            snprintf(x->warning, sizeof x->warning, "the last frame (%zu, at byte %lld) is cut "
                     "short and left out", x->nframes + 1, (long long)pos);
            break;
        }
        pos += fsize;
        x->nframes++;
    }
    if ((rc = push_offset(x, &cap, pos, err)))
        return rc;
    if (x->nframes == 0)
        return mm_err_set(err, MM_EEMPTY, "%s: no complete frame", x->path);
    return MM_OK;
}

int mm_xtc_open(const char *path, mm_xtc **out, mm_err *err)
{
    off_t size;
    mm_xtc *x = calloc(1, sizeof *x);
    int rc;
    if (!x || !(x->path = strdup(path))) {
        free(x);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    if ((rc = mm_xdr_open(path, &x->f, &size, err)))
        goto fail;
    if ((rc = build_index(x, size, err)))
        goto fail;
    *out = x;
    return MM_OK;
fail:
    mm_xtc_close(x);
    return rc;
}

size_t mm_xtc_natoms(const mm_xtc *x) { return x->natoms; }
size_t mm_xtc_nframes(const mm_xtc *x) { return x->nframes; }
int mm_xtc_truncated(const mm_xtc *x) { return x->truncated; }
const char *mm_xtc_warning(const mm_xtc *x) { return x->warning[0] ? x->warning : NULL; }

static void read_meta(const unsigned char *h, mm_traj_meta *meta)
{
    meta->step = mm_xdr_i32(h + 8);
    meta->time_ps = be_f32(h + 12);
    for (int i = 0; i < 9; i++)
        meta->box[i] = 10.0 * be_f32(h + 16 + 4 * i);
    meta->has_cell = mm_traj_cell_from_box(meta->box, meta->cell);
}

/* Frames of up to 9 atoms hold plain floats. */
static int read_plain(mm_xtc *x, size_t k, double *xyz, mm_err *err)
{
    unsigned char v[9 * 12];
    size_t len = 12 * x->natoms;
    if (read_at(x, x->offset[k] + XTC_HEADER, v, len) != len)
        return mm_err_set(err, MM_EIO, "%s: cannot read frame %zu", x->path, k + 1);
    for (size_t i = 0; i < 3 * x->natoms; i++) {
        float f = be_f32(v + 4 * i);
        if (!isfinite(f))
            return frame_error(x, k, "a coordinate is not finite", err);
        xyz[i] = 10.0 * f;
    }
    return MM_OK;
}

int mm_xtc_read_frame(mm_xtc *x, size_t k, double *xyz, mm_traj_meta *meta, mm_err *err)
{
    unsigned char h[XTC_CODED_HEADER];
    coded c;
    if (k >= x->nframes)
        return mm_err_set(err, MM_EINVAL, "%s: no frame %zu (the file has %zu)", x->path, k + 1,
                          x->nframes);
    size_t hlen = x->natoms <= 9 ? XTC_HEADER : XTC_CODED_HEADER;
    if (read_at(x, x->offset[k], h, hlen) != hlen)
        return mm_err_set(err, MM_EIO, "%s: cannot read frame %zu", x->path, k + 1);
    int rc = x->natoms <= 9 ? read_plain(x, k, xyz, err) : parse_coded(x, k, h, &c, err);
    if (rc || x->natoms <= 9)
        goto done;
    if (c.nbytes > x->cap) {
        unsigned char *nb = mm_realloc_array(x->buf, c.nbytes, 1);
        if (!nb)
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        x->buf = nb;
        x->cap = c.nbytes;
    }
    if (fread(x->buf, 1, c.nbytes, x->f) != c.nbytes)
        return mm_err_set(err, MM_EIO, "%s: cannot read frame %zu", x->path, k + 1);
    rc = decode(x, k, &c, xyz, err);
done:
    if (!rc && meta)
        read_meta(h, meta);
    return rc;
}

void mm_xtc_close(mm_xtc *x)
{
    if (!x)
        return;
    if (x->f)
        fclose(x->f);
    free(x->path);
    free(x->offset);
    free(x->buf);
    free(x);
}

/* ---- writing ---------------------------------------------------------- */

typedef struct {
    unsigned char *p;
    size_t pos;
    uint64_t acc;
    int nacc;
} bitwr;

static void put_bits(bitwr *w, int n, uint32_t v)
{
    w->acc = w->acc << n | (v & ((UINT64_C(1) << n) - 1));
    w->nacc += n;
    while (w->nacc >= 8) {
        w->nacc -= 8;
        w->p[w->pos++] = (unsigned char)(w->acc >> w->nacc);
    }
}

static void put_flush(bitwr *w)
{
    if (w->nacc > 0)
        w->p[w->pos++] = (unsigned char)(w->acc << (8 - w->nacc));
    w->nacc = 0;
}

/* The inverse of get_ints: v = (v0 * s1 + v1) * s2 + v2 as little-endian
 * bytes, sent in chunks of 8 bits, the last one of the remaining bits. */
static void put_ints(bitwr *w, int nbits, const uint32_t s[3], const int64_t v[3])
{
    unsigned char bytes[12] = {0};
    uint64_t t = (uint64_t)v[0];
    int nb = 0;
    for (; nb < 4; nb++, t >>= 8)
        bytes[nb] = (unsigned char)t;
    for (int i = 1; i < 3; i++) {
        uint64_t carry = (uint64_t)v[i];
        for (int j = 0; j < 12; j++) {
            carry += (uint64_t)bytes[j] * s[i];
            bytes[j] = (unsigned char)carry;
            carry >>= 8;
        }
    }
    int j = 0;
    for (; nbits > 8; nbits -= 8)
        put_bits(w, 8, bytes[j++]);
    put_bits(w, nbits, bytes[j]);
}

struct mm_xtc_writer {
    FILE *f;
    char *path;
    size_t natoms;
    double precision;
    long nframes;
    int failed, own;      /* own: w opened f and closes it */
    int64_t *ints;        /* 3 * natoms, the frame as integers */
    unsigned char *buf;   /* the compressed frame */
};

int mm_xtc_writer_begin(FILE *f, const char *name, size_t natoms, double precision,
                        mm_xtc_writer **out, mm_err *err)
{
    if (natoms == 0 || natoms > INT_MAX / 16)
        return mm_err_set(err, MM_EINVAL, "%s: cannot write an XTC of %zu atoms", name, natoms);
    if (precision == 0.0)
        precision = 1000.0;
    if (!(precision > 0.0) || !isfinite(precision))
        return mm_err_set(err, MM_EINVAL, "%s: the XTC precision must be positive", name);
    mm_xtc_writer *w = calloc(1, sizeof *w);
    if (!w || !(w->path = strdup(name)) || !(w->ints = mm_alloc_array(natoms, 3 * sizeof *w->ints))
        || !(w->buf = mm_alloc_array(natoms, 16))) {
        mm_xtc_writer_close(w, NULL);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    w->f = f;
    w->natoms = natoms;
    w->precision = (float)precision;
    *out = w;
    return MM_OK;
}

int mm_xtc_writer_open(const char *path, size_t natoms, double precision, mm_xtc_writer **out,
                       mm_err *err)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return mm_err_set(err, MM_EIO, "%s: cannot create: %s", path, strerror(errno));
    int rc = mm_xtc_writer_begin(f, path, natoms, precision, out, err);
    if (rc)
        fclose(f);
    else
        (*out)->own = 1;
    return rc;
}

static int64_t iabs64(int64_t v)
{
    return v < 0 ? -v : v;
}

static int near3(const int64_t *a, const int64_t *b, int64_t lim)
{
    return iabs64(a[0] - b[0]) < lim && iabs64(a[1] - b[1]) < lim && iabs64(a[2] - b[2]) < lim;
}

/* Rounds the frame to integers; fills the bounding box and the smallest
 * step between neighbours, which picks the first difference width. */
static int to_ints(mm_xtc_writer *w, const double *xyz, int64_t lo[3], int64_t hi[3],
                   int64_t *mindiff, mm_err *err)
{
    const double lim = INT_MAX - 2;
    *mindiff = INT64_MAX;
    for (size_t i = 0; i < w->natoms; i++) {
        int64_t *v = w->ints + 3 * i;
        for (int k = 0; k < 3; k++) {
            double f = xyz[3 * i + (size_t)k] / 10.0 * w->precision;
            if (!(fabs(f) < lim))
                return mm_err_set(err, MM_EINVAL, "%s: frame %ld, atom %zu: coordinate %g does "
                                  "not fit an XTC at precision %g", w->path, w->nframes + 1,
                                  i + 1, xyz[3 * i + (size_t)k], w->precision);
            v[k] = (int64_t)(f >= 0 ? f + 0.5 : f - 0.5);
            lo[k] = i ? (v[k] < lo[k] ? v[k] : lo[k]) : v[k];
            hi[k] = i ? (v[k] > hi[k] ? v[k] : hi[k]) : v[k];
        }
        if (i) {
            int64_t d = iabs64(v[0] - v[-3]) + iabs64(v[1] - v[-2]) + iabs64(v[2] - v[-1]);
            *mindiff = d < *mindiff ? d : *mindiff;
        }
    }
    for (int k = 0; k < 3; k++)
        if (hi[k] - lo[k] >= INT_MAX - 2)
            return mm_err_set(err, MM_EINVAL, "%s: frame %ld spans too far for an XTC at "
                              "precision %g", w->path, w->nframes + 1, w->precision);
    return MM_OK;
}

/* The encoder's view of a frame: the integer coordinates, how the first
 * atom of a group is sent, and the difference coder's state. */
typedef struct {
    int64_t *v;
    size_t n;
    int64_t lo[3];
    uint32_t sizeint[3];
    int bitsizeint[3], bitsize;
    int minidx, maxidx;
    int64_t larger;
} enc;

/* Whether the group at atom i moves the difference width: up when its
 * first atom was within the next width of its predecessor, down when the
 * width can shrink (confirmed by the run below). */
static int width_step(const enc *e, const smallstate *s, size_t i, const int64_t *prev)
{
    if (s->smallidx < e->maxidx && i >= 1 && near3(e->v + 3 * i, prev, e->larger))
        return 1;
    return s->smallidx > e->minidx ? -1 : 0;
}

static void put_first(bitwr *w, const enc *e, const int64_t *a)
{
    int64_t t[3] = {a[0] - e->lo[0], a[1] - e->lo[1], a[2] - e->lo[2]};
    if (e->bitsize == 0)
        for (int k = 0; k < 3; k++)
            put_bits(w, e->bitsizeint[k], (uint32_t)t[k]);
    else
        put_ints(w, e->bitsize, e->sizeint, t);
}

/* Sends the group starting at atom *i; returns the run length (3 per small
 * atom) for the next group's flag. */
static int encode_group(bitwr *w, enc *e, smallstate *s, size_t *i, int prevrun, int64_t *prev)
{
    int64_t *cur = e->v + 3 * *i, tmp[24];
    int dir = width_step(e, s, *i, prev), small = 0, run = 0;
    if (*i + 1 < e->n && near3(cur, cur + 3, s->smallnum)) {
        for (int k = 0; k < 3; k++) {
            int64_t t = cur[k];
            cur[k] = cur[k + 3];
            cur[k + 3] = t;
        }
        small = 1;
    }
    put_first(w, e, cur);
    memcpy(prev, cur, 3 * sizeof *prev);
    (*i)++;
    if (!small && dir == -1)
        dir = 0;
    while (small && run < 24) {
        cur = e->v + 3 * *i;
        int64_t d2 = 0;
        for (int k = 0; k < 3; k++) {
            d2 += (cur[k] - prev[k]) * (cur[k] - prev[k]);
            tmp[run++] = cur[k] - prev[k] + s->smallnum;
        }
        if (dir == -1 && d2 >= s->smaller * s->smaller)
            dir = 0;
        memcpy(prev, cur, 3 * sizeof *prev);
        (*i)++;
        small = *i < e->n && near3(e->v + 3 * *i, prev, s->smallnum);
    }
    if (run != prevrun || dir != 0) {
        put_bits(w, 1, 1);
        put_bits(w, 5, (uint32_t)(run + dir + 1));
    } else {
        put_bits(w, 1, 0);
    }
    for (int r = 0; r < run; r += 3)
        put_ints(w, s->smallidx, s->sizesmall, tmp + r);
    if (dir != 0)
        small_step(s, dir);
    return run;
}

/* Compresses the frame in w->ints into w->buf; returns the byte count and
 * the starting difference index. */
static size_t encode(mm_xtc_writer *w, const int64_t lo[3], const int64_t hi[3],
                     int64_t mindiff, int *smallidx)
{
    enc e = {w->ints, w->natoms, {lo[0], lo[1], lo[2]}, {0, 0, 0}, {0, 0, 0}, 0, 0, 0, 0};
    int big = 0;
    for (int k = 0; k < 3; k++) {
        e.sizeint[k] = (uint32_t)(hi[k] - lo[k] + 1);
        big |= e.sizeint[k] > 0xffffff;
    }
    for (int k = 0; k < 3; k++)
        e.bitsizeint[k] = big ? bits_of(e.sizeint[k]) : 0;
    e.bitsize = big ? 0 : bits_of_product(e.sizeint);
    int idx = FIRSTIDX;
    while (idx < NMAGIC - 1 && magicints[idx] < mindiff)
        idx++;
    *smallidx = idx;
    e.maxidx = idx + 8 < NMAGIC - 1 ? idx + 8 : NMAGIC - 1;
    e.minidx = e.maxidx - 8;
    e.larger = magicints[e.maxidx] / 2;
    smallstate s;
    small_set(&s, idx);
    s.smaller = magicints[idx - 1 > FIRSTIDX ? idx - 1 : FIRSTIDX] / 2;
    bitwr b = {w->buf, 0, 0, 0};
    int64_t prev[3] = {0, 0, 0};
    int run = 0;
    for (size_t i = 0; i < w->natoms;)
        run = encode_group(&b, &e, &s, &i, run, prev);
    put_flush(&b);
    return b.pos;
}

static void put_header(unsigned char *h, const mm_xtc_writer *w, const mm_traj_meta *meta)
{
    double box[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    int any = 0;
    if (meta) {
        for (int i = 0; i < 9; i++)
            any |= meta->box[i] != 0.0;
        if (any)
            memcpy(box, meta->box, sizeof box);
        else if (meta->has_cell)
            mm_traj_box_from_cell(meta->cell, box);
    }
    put_be32(h, XTC_MAGIC);
    put_be32(h + 4, (uint32_t)w->natoms);
    put_be32(h + 8, (uint32_t)(int32_t)(meta ? meta->step : w->nframes));
    put_f32(h + 12, (float)(meta ? meta->time_ps : (double)w->nframes));
    for (int i = 0; i < 9; i++)
        put_f32(h + 16 + 4 * i, (float)(box[i] / 10.0));
    put_be32(h + 52, (uint32_t)w->natoms);
}

static int write_coded(mm_xtc_writer *w, const double *xyz, unsigned char *h, mm_err *err)
{
    int64_t lo[3], hi[3], mindiff;
    int rc = to_ints(w, xyz, lo, hi, &mindiff, err), smallidx;
    if (rc)
        return rc;
    put_f32(h + 56, (float)w->precision);
    for (int k = 0; k < 3; k++) {
        put_be32(h + 60 + 4 * k, (uint32_t)(int32_t)lo[k]);
        put_be32(h + 72 + 4 * k, (uint32_t)(int32_t)hi[k]);
    }
    size_t nbytes = encode(w, lo, hi, mindiff, &smallidx);
    put_be32(h + 84, (uint32_t)smallidx);
    put_be32(h + 88, (uint32_t)nbytes);
    static const unsigned char pad[4] = {0, 0, 0, 0};
    if (fwrite(h, 1, XTC_CODED_HEADER, w->f) != XTC_CODED_HEADER
        || fwrite(w->buf, 1, nbytes, w->f) != nbytes
        || fwrite(pad, 1, (4 - nbytes % 4) % 4, w->f) != (4 - nbytes % 4) % 4)
        return mm_err_set(err, MM_EIO, "%s: cannot write: %s", w->path, strerror(errno));
    return MM_OK;
}

static int write_plain(mm_xtc_writer *w, const double *xyz, unsigned char *h, mm_err *err)
{
    unsigned char v[9 * 12];
    for (size_t i = 0; i < 3 * w->natoms; i++) {
        if (!isfinite(xyz[i]))
            return mm_err_set(err, MM_EINVAL, "%s: frame %ld: a coordinate is not finite",
                              w->path, w->nframes + 1);
        put_f32(v + 4 * i, (float)(xyz[i] / 10.0));
    }
    if (fwrite(h, 1, XTC_HEADER, w->f) != XTC_HEADER
        || fwrite(v, 1, 12 * w->natoms, w->f) != 12 * w->natoms)
        return mm_err_set(err, MM_EIO, "%s: cannot write: %s", w->path, strerror(errno));
    return MM_OK;
}

int mm_xtc_writer_frame(mm_xtc_writer *w, const double *xyz, const mm_traj_meta *meta,
                        mm_err *err)
{
    unsigned char h[XTC_CODED_HEADER];
    put_header(h, w, meta);
    int rc = w->natoms <= 9 ? write_plain(w, xyz, h, err) : write_coded(w, xyz, h, err);
    if (rc == MM_EIO)
        w->failed = 1;
    if (!rc)
        w->nframes++;
    return rc;
}

int mm_xtc_writer_close(mm_xtc_writer *w, mm_err *err)
{
    if (!w)
        return MM_OK;
    int bad = w->failed;
    if (w->f && w->own)
        bad |= fclose(w->f) != 0;
    else if (w->f)
        bad |= fflush(w->f) != 0 || ferror(w->f);
    int rc = bad ? mm_err_set(err, MM_EIO, "%s: cannot write the XTC file", w->path) : MM_OK;
    free(w->path);
    free(w->ints);
    free(w->buf);
    free(w);
    return rc;
}
