/* viz/image.h — the OpenImageIO adapter: write, read and compare images.
 *
 * Pixels are 8 bits per channel, interleaved, rows top to bottom (what
 * mm_scene_render_rgba gives).  The format follows the file extension (.png,
 * .tif/.tiff, .exr, .gif, .jpg, anything OpenImageIO writes); EXR stores
 * half floats in [0,1], GIF and JPEG drop the alpha channel.
 *
 * No writer leaves a truncated file: each follows formats/outfile.h — a
 * hidden temporary file beside the target (a symbolic link's target; the
 * replaced file's mode kept), renamed into place only when the whole image
 * (or animation) is written and flushed; a device or FIFO written directly.
 * Every write is checked ("PATH: write error: REASON").  The _h variants
 * take hooks (may be NULL) that hear of each temporary file and may defer
 * its rename (the CLI's signal cleanup and end-of-command commit).
 *
 * Ownership: mm_image_read and mm_image_mosaic return an mm_image the caller
 * releases with mm_image_free; mm_anim_open returns a writer that
 * mm_anim_close (keep the file) or mm_anim_free (discard it) releases.  Input
 * buffers stay the caller's.
 */
#ifndef MM_VIZ_IMAGE_H
#define MM_VIZ_IMAGE_H

#include <stddef.h>

#include "core/err.h"
#include "formats/outfile.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_image {
    int width, height, channels;
    unsigned char *px;  /* width*height*channels bytes, top row first */
} mm_image;

void mm_image_free(mm_image *im);

/* Writes one image (channels 1, 3 or 4). */
int mm_image_write(const char *path, int width, int height, int channels,
                   const unsigned char *px, mm_err *err);
int mm_image_write_h(const char *path, const mm_outfile_hooks *hooks, int width, int height,
                     int channels, const unsigned char *px, mm_err *err);

/* Reads the first subimage of a file, converted to 8 bits per channel. */
int mm_image_read(const char *path, mm_image **out, mm_err *err);

/* The number of subimages (animation frames, TIFF pages) in a file. */
int mm_image_count_subimages(const char *path, int *n, mm_err *err);

/* An animation written frame by frame (GIF; also multi-page TIFF), so a
 * trajectory never has to be held in memory whole. */
typedef struct mm_anim mm_anim;

/* fps > 0 frames per second (GIF stores delays in 1/100 s, so rates above
 * 50 play back at most at 50), loop 1: repeat forever.  Frames are RGBA8 of
 * width x height. */
int mm_anim_open(const char *path, int width, int height, double fps,
                 mm_anim **out, mm_err *err);
int mm_anim_open_h(const char *path, const mm_outfile_hooks *hooks, int width, int height,
                   double fps, mm_anim **out, mm_err *err);
int mm_anim_add(mm_anim *a, const unsigned char *rgba, mm_err *err);
/* Finishes the file and renames it into place; frees a in every case.  An
 * animation with no frame is an error (MM_EEMPTY) and leaves no file. */
int mm_anim_close(mm_anim *a, mm_err *err);
/* Discards an unfinished animation (no file is left); accepts NULL. */
void mm_anim_free(mm_anim *a);

/* All n RGBA8 frames at once into an animated GIF. */
int mm_image_write_gif(const char *path, int width, int height, size_t n,
                       const unsigned char *const *frames, double fps,
                       mm_err *err);

/* Lays n RGBA8 frames of width x height out in rows of `columns` (0: all in
 * one row), left to right then top to bottom; unused cells are white. */
int mm_image_mosaic(int width, int height, size_t n,
                    const unsigned char *const *frames, int columns,
                    mm_image **out, mm_err *err);

/* mm_image_mosaic written to a file: a film strip. */
int mm_image_write_strip(const char *path, int width, int height, size_t n,
                         const unsigned char *const *frames, int columns,
                         mm_err *err);
int mm_image_write_strip_h(const char *path, const mm_outfile_hooks *hooks, int width,
                           int height, size_t n, const unsigned char *const *frames,
                           int columns, mm_err *err);

typedef struct mm_image_diff {
    double mean_abs;    /* mean absolute difference over all channel values,
                           in 8-bit levels (0..255) */
    double max_abs;     /* largest absolute difference, 8-bit levels */
    size_t n_differ;    /* pixels with some channel differing by > tol */
    double fraction;    /* n_differ / (width*height) */
} mm_image_diff;

/* Compares two images of equal size and channel count through
 * ImageBufAlgo::compare; tol is in 8-bit levels (0: any difference counts). */
int mm_image_compare(const mm_image *a, const mm_image *b, double tol,
                     mm_image_diff *out, mm_err *err);

#ifdef __cplusplus
}
#endif

#endif
