/* viz/gif.c — median-cut palettes and GIF LZW; see viz/gif.h. */
#include "viz/gif.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

#define NBITS 6          /* histogram bits per channel */
#define NLEV (1 << NBITS)
#define NBINS (1 << (3 * NBITS))
#define NCOLORS 256
#define HASH_BITS 13     /* 8192 slots for at most 4096 codes */
#define MAX_CODE 4096

typedef struct bin {
    uint64_t n, r, g, b;  /* pixel count and channel sums */
} bin;

typedef struct box {
    size_t begin, end;    /* range of gif.occ */
    uint64_t count;
    int axis, range;      /* longest side (0 r, 1 g, 2 b) and its length */
} box;

typedef struct lzw {
    FILE *f;
    uint32_t acc;         /* bits not yet written, LSB first */
    int nacc, size, clear_next;
    unsigned next;        /* next free code */
    unsigned char block[256];
    int nblock;
    int32_t key[1 << HASH_BITS];
    uint16_t code[1 << HASH_BITS];
} lzw;

struct mm_gif {
    FILE *f;
    int w, h, delay;
    bin *bins;
    uint32_t *occ, *tmp;
    int16_t *lut;         /* bin -> nearest palette entry, -1 not yet known */
    unsigned char *amp;   /* bin -> dither spread of its box, 8-bit levels */
    int dither, lossy;    /* dither asked for; this frame needs it */
    unsigned char *idx;
    box boxes[NCOLORS];
    unsigned char palette[3 * NCOLORS];
    lzw z;
};

static void put16(FILE *f, unsigned v)
{
    fputc((int)(v & 0xff), f);
    fputc((int)(v >> 8), f);
}

static int chan(uint32_t b, int axis)
{
    return (int)(b >> (2 * NBITS - NBITS * axis)) & (NLEV - 1);
}

static uint32_t key_of(int r, int g, int b)
{
    int s = 8 - NBITS;
    return (uint32_t)(r >> s) << (2 * NBITS) | (uint32_t)(g >> s) << NBITS | (uint32_t)(b >> s);
}

/* The 8x8 Bayer matrix: thresholds 0..63 spread evenly over every 2x2, 4x4
 * and 8x8 block, so the dither has no low-frequency pattern. */
static const unsigned char bayer8[8][8] = {
    {0, 32, 8, 40, 2, 34, 10, 42},  {48, 16, 56, 24, 50, 18, 58, 26},
    {12, 44, 4, 36, 14, 46, 6, 38}, {60, 28, 52, 20, 62, 30, 54, 22},
    {3, 35, 11, 43, 1, 33, 9, 41},  {51, 19, 59, 27, 49, 17, 57, 25},
    {15, 47, 7, 39, 13, 45, 5, 37}, {63, 31, 55, 23, 61, 29, 53, 21}};

/* ---------------------------------------------------------------- palette */

static void measure(const mm_gif *g, box *b)
{
    int lo[3] = {NLEV - 1, NLEV - 1, NLEV - 1}, hi[3] = {0, 0, 0};
    b->count = 0;
    for (size_t i = b->begin; i < b->end; i++) {
        b->count += g->bins[g->occ[i]].n;
        for (int a = 0; a < 3; a++) {
            int c = chan(g->occ[i], a);
            lo[a] = c < lo[a] ? c : lo[a];
            hi[a] = c > hi[a] ? c : hi[a];
        }
    }
    b->axis = 0;
    for (int a = 1; a < 3; a++)
        if (hi[a] - lo[a] > hi[b->axis] - lo[b->axis])
            b->axis = a;
    b->range = hi[b->axis] - lo[b->axis];
}

/* Splits box b at the pixel-weighted median of its longest side (a stable
 * counting sort on that channel, so the result depends on nothing else). */
static void split(mm_gif *g, box *b, box *out)
{
    size_t start[NLEV + 1] = {0};
    for (size_t i = b->begin; i < b->end; i++)
        start[chan(g->occ[i], b->axis) + 1]++;
    for (int c = 1; c <= NLEV; c++)
        start[c] += start[c - 1];
    for (size_t i = b->begin; i < b->end; i++)
        g->tmp[start[chan(g->occ[i], b->axis)]++] = g->occ[i];
    memcpy(g->occ + b->begin, g->tmp, (b->end - b->begin) * sizeof *g->occ);
    uint64_t half = b->count / 2, run = 0;
    size_t cut = b->begin + 1;
    for (size_t i = b->begin; i + 1 < b->end; i++) {
        run += g->bins[g->occ[i]].n;
        cut = i + 1;
        if (run >= half && chan(g->occ[i], b->axis) != chan(g->occ[i + 1], b->axis))
            break;
    }
    out->begin = cut;
    out->end = b->end;
    b->end = cut;
    measure(g, b);
    measure(g, out);
}

static int quantize(mm_gif *g, const unsigned char *rgba)
{
    size_t npx = (size_t)g->w * g->h, nocc = 0;
    memset(g->bins, 0, NBINS * sizeof *g->bins);
    for (size_t i = 0; i < npx; i++) {
        const unsigned char *p = rgba + 4 * i;
        uint32_t k = key_of(p[0], p[1], p[2]);
        bin *b = &g->bins[k];
        if (b->n++ == 0)
            g->occ[nocc++] = k;
        b->r += p[0];
        b->g += p[1];
        b->b += p[2];
    }
    int nb = 1;
    g->boxes[0].begin = 0;
    g->boxes[0].end = nocc;
    measure(g, &g->boxes[0]);
    while (nb < NCOLORS) {
        int best = -1;
        double score = 0;
        for (int i = 0; i < nb; i++) {
            double s = (double)g->boxes[i].count * g->boxes[i].range;
            if (g->boxes[i].end - g->boxes[i].begin > 1 && s > score) {
                score = s;
                best = i;
            }
        }
        if (best < 0)
            break;
        split(g, &g->boxes[best], &g->boxes[nb++]);
    }
    memset(g->palette, 0, sizeof g->palette);
    memset(g->lut, 0xff, NBINS * sizeof *g->lut);
    /* Few enough colours that each bin has its own entry: no dither needed. */
    g->lossy = nocc > (size_t)nb;
    for (int i = 0; i < nb; i++) {
        uint64_t s[3] = {0, 0, 0}, n = 0;
        for (size_t j = g->boxes[i].begin; j < g->boxes[i].end; j++) {
            const bin *b = &g->bins[g->occ[j]];
            s[0] += b->r, s[1] += b->g, s[2] += b->b, n += b->n;
            if (!g->lossy)
                g->lut[g->occ[j]] = (int16_t)i;
            g->amp[g->occ[j]] = (unsigned char)((g->boxes[i].range + 1) << (8 - NBITS));
        }
        for (int c = 0; c < 3 && n; c++)
            g->palette[3 * i + c] = (unsigned char)((s[c] + n / 2) / n);
    }
    return nb;
}

/* The palette entry nearest (squared RGB distance, lowest index on a tie)
 * to the centre of histogram bin k, found once per bin and frame. */
static int nearest(mm_gif *g, uint32_t k, int nb)
{
    if (g->lut[k] >= 0)
        return g->lut[k];
    int half = 1 << (7 - NBITS), best = 0;
    long bd = -1;
    for (int i = 0; i < nb; i++) {
        long d = 0;
        for (int a = 0; a < 3; a++) {
            long e = (long)(chan(k, a) << (8 - NBITS)) + half - g->palette[3 * i + a];
            d += e * e;
        }
        if (bd < 0 || d < bd) {
            bd = d;
            best = i;
        }
    }
    g->lut[k] = (int16_t)best;
    return best;
}

/* Maps every pixel to the palette, each channel first offset by the Bayer
 * threshold of its position (ordered dithering) scaled to the size of the
 * palette box its colour fell in (about the spacing of the palette colours
 * there, so dense palettes get little noise): a smooth gradient
 * between two palette colours becomes a fine mix of both instead of a flat
 * band.  The offset depends on the position only, so a still region stays
 * still from frame to frame (error diffusion would make it crawl). */
static void map_pixels(mm_gif *g, const unsigned char *rgba, int nb)
{
    int dither = g->dither && g->lossy;
    for (int y = 0; y < g->h; y++)
        for (int x = 0; x < g->w; x++) {
            size_t i = (size_t)y * g->w + x;
            const unsigned char *p = rgba + 4 * i;
            int amp = dither ? g->amp[key_of(p[0], p[1], p[2])] : 0;
            int off = ((2 * bayer8[y & 7][x & 7] - 63) * amp) / 128;
            int c[3];
            for (int a = 0; a < 3; a++) {
                int v = p[a] + off;
                c[a] = v < 0 ? 0 : v > 255 ? 255 : v;
            }
            g->idx[i] = (unsigned char)nearest(g, key_of(c[0], c[1], c[2]), nb);
        }
}

/* ---------------------------------------------------------------- LZW */

static void flush_block(lzw *z)
{
    if (z->nblock == 0)
        return;
    fputc(z->nblock, z->f);
    fwrite(z->block, 1, (size_t)z->nblock, z->f);
    z->nblock = 0;
}

static void put_byte(lzw *z, unsigned char c)
{
    z->block[z->nblock++] = c;
    if (z->nblock == 255)
        flush_block(z);
}

static void reset_table(lzw *z)
{
    memset(z->key, 0xff, sizeof z->key);
    z->next = 258;
}

/* Writes a code at the current width, then widens as the decoder will (the
 * rule of compress(1)'s output(): once the next free code no longer fits). */
static void emit(lzw *z, unsigned code)
{
    z->acc |= (uint32_t)code << z->nacc;
    z->nacc += z->size;
    while (z->nacc >= 8) {
        put_byte(z, (unsigned char)(z->acc & 0xff));
        z->acc >>= 8;
        z->nacc -= 8;
    }
    if (z->clear_next) {
        z->size = 9;
        z->clear_next = 0;
    } else if (z->next > (1u << z->size) - 1 && z->size < 12) {
        z->size++;
    }
}

static size_t slot_of(const lzw *z, int32_t key)
{
    size_t h = ((uint32_t)key * 2654435761u) >> (32 - HASH_BITS);
    while (z->key[h] != -1 && z->key[h] != key)
        h = (h + 1) & ((1u << HASH_BITS) - 1);
    return h;
}

static void compress(lzw *z, const unsigned char *idx, size_t n)
{
    z->acc = 0;
    z->nacc = 0;
    z->nblock = 0;
    z->size = 9;
    z->clear_next = 0;
    reset_table(z);
    emit(z, 256);
    unsigned prefix = idx[0];
    for (size_t i = 1; i < n; i++) {
        int32_t key = (int32_t)(prefix << 8 | idx[i]);
        size_t h = slot_of(z, key);
        if (z->key[h] == key) {
            prefix = z->code[h];
            continue;
        }
        emit(z, prefix);
        if (z->next < MAX_CODE) {
            z->key[h] = key;
            z->code[h] = (uint16_t)z->next++;
        } else {
            reset_table(z);
            z->clear_next = 1;
            emit(z, 256);
        }
        prefix = idx[i];
    }
    emit(z, prefix);
    emit(z, 257);
    if (z->nacc > 0)
        put_byte(z, (unsigned char)(z->acc & 0xff));
    flush_block(z);
    fputc(0, z->f);
}

/* ---------------------------------------------------------------- file */

int mm_gif_open(const char *path, int width, int height, double fps, mm_gif **out,
                mm_err *err)
{
    if (width < 1 || height < 1 || width > 65535 || height > 65535 || !(fps > 0))
        return mm_err_set(err, MM_EINVAL, "%s: bad GIF size %dx%d or rate %g", path, width,
                          height, fps);
    mm_gif *g = calloc(1, sizeof *g);
    size_t npx = mm_size_mul((size_t)width, (size_t)height);
    if (g) {
        g->bins = mm_alloc_array(NBINS, sizeof *g->bins);
        g->occ = mm_alloc_array(NBINS, sizeof *g->occ);
        g->tmp = mm_alloc_array(NBINS, sizeof *g->tmp);
        g->lut = mm_alloc_array(NBINS, sizeof *g->lut);
        g->amp = mm_alloc_array(NBINS, 1);
        g->dither = 1;
        g->idx = mm_alloc_array(npx, 1);
    }
    if (!g || !g->bins || !g->occ || !g->tmp || !g->lut || !g->amp || !g->idx) {
        mm_gif_free(g);
        return mm_err_set(err, MM_ENOMEM, "%s: out of memory", path);
    }
    if (!(g->f = fopen(path, "wb"))) {
        int e = errno;
        mm_gif_free(g);
        return mm_err_set(err, MM_EIO, "%s: %s", path, strerror(e));
    }
    g->w = width;
    g->h = height;
    g->delay = (int)lround(100.0 / fps);
    g->delay = g->delay < 2 ? 2 : g->delay > 65535 ? 65535 : g->delay;
    g->z.f = g->f;
    fwrite("GIF89a", 1, 6, g->f);
    put16(g->f, (unsigned)width);
    put16(g->f, (unsigned)height);
    fwrite("\x70\x00\x00", 1, 3, g->f);  /* no global table, 8-bit colour */
    fwrite("\x21\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00", 1, 19, g->f);  /* loop forever */
    *out = g;
    return MM_OK;
}

int mm_gif_add(mm_gif *g, const unsigned char *rgba, mm_err *err)
{
    if (!g || !rgba)
        return mm_err_set(err, MM_EINVAL, "gif: no encoder or frame");
    map_pixels(g, rgba, quantize(g, rgba));
    fwrite("\x21\xf9\x04\x04", 1, 4, g->f);  /* graphic control: keep the frame */
    put16(g->f, (unsigned)g->delay);
    fwrite("\x00\x00\x2c\x00\x00\x00\x00", 1, 7, g->f);
    put16(g->f, (unsigned)g->w);
    put16(g->f, (unsigned)g->h);
    fputc(0x87, g->f);  /* a local table of 256 colours */
    fwrite(g->palette, 1, sizeof g->palette, g->f);
    fputc(8, g->f);
    compress(&g->z, g->idx, (size_t)g->w * g->h);
    if (ferror(g->f))
        return mm_err_set(err, MM_EIO, "write error: %s", strerror(errno));
    return MM_OK;
}

void mm_gif_set_dither(mm_gif *g, int on)
{
    if (g)
        g->dither = on != 0;
}

int mm_gif_close(mm_gif *g, mm_err *err)
{
    if (!g)
        return mm_err_set(err, MM_EINVAL, "gif: no encoder");
    fputc(0x3b, g->f);
    int bad = ferror(g->f) != 0;
    bad |= fclose(g->f) != 0;
    g->f = NULL;
    int e = errno;
    mm_gif_free(g);
    return bad ? mm_err_set(err, MM_EIO, "write error: %s", strerror(e)) : MM_OK;
}

void mm_gif_free(mm_gif *g)
{
    if (!g)
        return;
    if (g->f)
        fclose(g->f);
    free(g->bins);
    free(g->occ);
    free(g->tmp);
    free(g->lut);
    free(g->amp);
    free(g->idx);
    free(g);
}
