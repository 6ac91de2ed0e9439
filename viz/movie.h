/* viz/movie.h — MP4 (H.264) and WebM (VP9) movies through FFmpeg's
 * libraries, behind viz/image.h's animation writer (mm_anim_open on a path
 * ending in .mp4 or .webm).
 *
 * MP4 takes libx264 (yuv420p, CRF 18, preset medium), WebM libvpx-vp9
 * (CRF 30, good quality); each encoder runs on one thread with FFmpeg's
 * bit-exact flags set on codec and muxer (no version strings, no creation
 * time), so the same frames give the same bytes.  Odd sizes are padded to
 * even (yuv420p halves the chroma) by repeating the last row or column.
 *
 * Ownership: mm_movie_open returns an encoder writing to a file it creates
 * and owns; mm_movie_close finishes the file and frees the encoder in every
 * case; mm_movie_free (accepts NULL) frees it without finishing.  Neither
 * removes the file: viz/image.cpp writes to a temporary name and renames or
 * deletes it.
 */
#ifndef MM_VIZ_MOVIE_H
#define MM_VIZ_MOVIE_H

#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_movie mm_movie;

enum { MM_MOVIE_MP4 = 1, MM_MOVIE_WEBM = 2 };

/* kind MM_MOVIE_MP4 or MM_MOVIE_WEBM; width, height in 2..16384; fps > 0
 * (stored as a rational with denominator up to 1001). */
int mm_movie_open(const char *path, int kind, int width, int height, double fps,
                  mm_movie **out, mm_err *err);

/* One RGBA8 frame, rows top to bottom (alpha ignored). */
int mm_movie_add(mm_movie *m, const unsigned char *rgba, mm_err *err);

int mm_movie_close(mm_movie *m, mm_err *err);
void mm_movie_free(mm_movie *m);

#ifdef __cplusplus
}
#endif

#endif
