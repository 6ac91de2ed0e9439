/* viz/gif.h — the animated GIF encoder behind viz/image.h's GIF writer.
 *
 * Our own because OpenImageIO's GIF writer quantizes more slowly than we
 * render (timings: HACKING.md, "Algorithms"): per frame, a median cut over
 * an 18-bit colour histogram (6 bits per channel) gives a 256-colour local
 * palette; when the frame has more colours than that, each pixel, offset by an 8x8 ordered (Bayer) dither as wide as
 * the median-cut box its colour fell in, takes the nearest palette colour, so gradients show no flat
 * bands; the dither depends on the pixel's position only, so still regions
 * do not flicker from frame to frame (error diffusion would).  The indices
 * are LZW-compressed as GIF89a wants.  Frames loop forever; the delay is 100/fps hundredths of a
 * second (at least 2).  Output is a pure function of the pixels.
 *
 * Ownership: mm_gif_open returns an encoder writing to a file it creates and
 * owns; mm_gif_close finishes and closes the file and frees the encoder in
 * every case; mm_gif_free (accepts NULL) closes it without the trailer.
 * Neither removes the file: viz/image.cpp writes to a temporary name and
 * renames or deletes it.
 */
#ifndef MM_VIZ_GIF_H
#define MM_VIZ_GIF_H

#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_gif mm_gif;

/* width, height in 1..65535; fps > 0. */
int mm_gif_open(const char *path, int width, int height, double fps, mm_gif **out,
                mm_err *err);

/* One RGBA8 frame, rows top to bottom (alpha ignored). */
int mm_gif_add(mm_gif *g, const unsigned char *rgba, mm_err *err);

/* on 0: no dither (each pixel takes the palette colour nearest its own;
 * for comparison in tests).  Dithering is on by default. */
void mm_gif_set_dither(mm_gif *g, int on);

int mm_gif_close(mm_gif *g, mm_err *err);
void mm_gif_free(mm_gif *g);

#ifdef __cplusplus
}
#endif

#endif
