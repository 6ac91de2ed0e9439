/* viz/gif.h — the animated GIF encoder behind viz/image.h's GIF writer.
 *
 * Our own because OpenImageIO's GIF writer quantizes more slowly than we
 * render (timings: HACKING.md, "Algorithms"): per frame, a median cut over a 15-bit colour histogram gives a 256-colour local palette
 * (each histogram cell maps to the box it fell in; no dithering, which would
 * make neighbouring frames flicker), and the indices are LZW-compressed as
 * GIF89a wants.  Frames loop forever; the delay is 100/fps hundredths of a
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

int mm_gif_close(mm_gif *g, mm_err *err);
void mm_gif_free(mm_gif *g);

#ifdef __cplusplus
}
#endif

#endif
