/* formats/source.h — any multi-frame input as a stream of frames.
 *
 * A source is one of: a multi-model PDB or multi-frame XYZ (each model is a
 * frame), a DCD trajectory with a topology file (each frame is the
 * topology's atoms at the DCD's coordinates), or a list of structure files
 * (each file is a frame; given as several paths, or as a .txt/.list file
 * naming one path per line, relative to the list's folder, as mdpocket
 * takes them).  Frames of a list may hold different atoms.
 *
 * The source owns what it reads.  A frame lends a molecule and the 1-based
 * model to use in it; mm_frame_release returns what the frame owned.
 * mm_source_frame is not thread-safe on one source: load frames from one
 * thread and hand them out.
 */
#ifndef MM_FORMATS_SOURCE_H
#define MM_FORMATS_SOURCE_H

#include <stddef.h>

#include "core/api.h"
#include "core/mol.h"
#include "core/pbc.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_source mm_source;

typedef struct mm_frame {
    const mm_mol *mol;   /* borrowed from the source or owned (see owned) */
    int model;           /* 1-based model of mol that is this frame */
    mm_mol *owned;       /* non-NULL when the frame owns mol */
    char label[256];     /* the file or "file#frame" for reports */
    double cell[6];      /* the frame's box (a b c alpha beta gamma), when has_cell */
    int has_cell;
    double time_ps;      /* simulation time, when has_time */
    int has_time;
    long step;           /* MD step, when the format has one (else 0) */
} mm_frame;

/* paths: npaths inputs (one path may be a list file).  top: the topology
 * for a DCD (required then, ignored otherwise).  format: as in mm_read. */
MM_API int mm_source_open(const char *const *paths, size_t npaths, const char *top,
                   const char *format, mm_source **out, mm_err *err);

/* Number of frames. */
MM_API size_t mm_source_nframes(const mm_source *s);

/* NULL, or what the input says against itself that was not an error (a
 * DCD's cut last frame or wrong header frame count; see formats/dcd.h), for
 * the caller to show as a warning.  Owned by s. */
MM_API const char *mm_source_warning(const mm_source *s);

/* 1 when the frames all share one atom list (a trajectory), 0 for lists. */
MM_API int mm_source_fixed_atoms(const mm_source *s);

/* Frame k (0-based) into *f, which the caller passes to mm_frame_release
 * when done; f->mol stays valid until then (and until mm_source_free). */
MM_API int mm_source_frame(mm_source *s, size_t k, mm_frame *f, mm_err *err);

/* Frees what f owns (f->owned) and clears f; the source's own molecules
 * stay.  Accepts a zeroed frame. */
MM_API void mm_frame_release(mm_frame *f);

/* Periodic boundaries (core/pbc.h).  By default every frame with a usable
 * box (a DCD unit cell, a PDB CRYST1, the box of an MD format) has its
 * molecules made whole before it is handed out (a multi-model file's model
 * once, in place); on 0, frames come as the file has them.  Call before the
 * first frame. */
MM_API void mm_source_set_unwrap(mm_source *s, int on);

/* What unwrapping did over the frames handed out so far. */
MM_API void mm_source_pbc_stats(const mm_source *s, mm_pbc_stats *st);

/* NULL, or a sentence about the bonds a residue topology says exist that
 * are stretched past 4 Å in the first frame handed out without a box
 * (mm_pbc_stretched): molecules broken across a box the input does not
 * give.  Owned by s. */
MM_API const char *mm_source_stretched(const mm_source *s);

/* Releases s and every molecule it read (frames lent from it become invalid); accepts NULL. */
MM_API void mm_source_free(mm_source *s);

/* 1 when path names a DCD file (by its extension). */
MM_API int mm_source_is_dcd(const char *path);

#ifdef __cplusplus
}
#endif

#endif
