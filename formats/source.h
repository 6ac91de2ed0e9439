/* formats/source.h — any multi-frame input as a stream of frames.
 *
 * A source is one of: a multi-model PDB or mmCIF, multi-frame XYZ or
 * multi-frame GRO (each model is a frame), a DCD, XTC or TRR trajectory
 * with a topology file (PDB, mmCIF, GRO, PSF, ...; each frame is the
 * topology's atoms at the trajectory's coordinates; a TRR's frames without
 * coordinates are skipped), or a list of structure files
 * (each file is a frame; given as several paths, or as a .txt/.list file
 * naming one path per line, relative to the list's folder, as mdpocket
 * takes them).  Frames of a list may hold different atoms.
 *
 * Every input (a path given, or a line of a list file) may carry its own
 * model or frame and atom selection: PATH[@K][{SELECTION}] (":{" is
 * accepted for "{"; see mm_source_input_parse).  An input with @K is one
 * frame (model K of a multi-model file, frame K of a trajectory); a single
 * input without @K but with a selection is every frame of it, each lending
 * that selection (mm_frame.select).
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
#include "core/atomsel.h"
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
    char label[256];     /* the file or "file#frame" (frame of the input,
                            1-based, whatever the range) for reports */
    double cell[6];      /* a, b, c (Å), alpha, beta, gamma (degrees) */
    int has_cell;        /* 1 when the frame (or its file) gives a box */
    double time_ps;      /* simulation time, when has_time */
    int has_time;        /* 1 for XTC, TRR, DCD (header clock) and .gro ("t=") frames */
    long step;           /* MD step, -1 when unknown */
    const mm_atomsel *select; /* the input's own selection, NULL for none; owned by the source */
} mm_frame;

/* What a source says about itself (molmorph info on a trajectory). */
typedef struct mm_source_summary {
    const char *format;  /* "dcd", "pdb", "gro", "xyz", "list", ... (static) */
    size_t frames;       /* frames in the input (before any range) */
    size_t atoms;        /* atoms per frame (first model's; 0 for a list) */
    double cell[6];      /* the first frame's box, when has_cell */
    int has_cell;
    int has_time;        /* the format gives simulation times */
    double first_time_ps;
    double dt_ps;        /* time between frames (0 when unknown) */
    long first_step;     /* -1 when unknown */
    long step_interval;  /* MD steps between frames (0 when unknown) */
} mm_source_summary;

/* One input argument split into its parts. */
typedef struct mm_source_input {
    char *path;          /* owned */
    int k;               /* @K (model or frame, 1-based), 0 when absent */
    char *select;        /* the {SELECTION} text, NULL when absent; owned */
} mm_source_input;

/* Splits arg as PATH[@K][{SELECTION}] into *out (cleared first; release
 * with mm_source_input_clear).  An argument that exists as a file as
 * written (or "-") is all path.  Fails with MM_EINVAL for a bad @K or an
 * empty {}; the selection text is not compiled here. */
MM_API int mm_source_input_parse(const char *arg, mm_source_input *out, mm_err *err);

/* Frees what in owns and zeroes it; accepts a zeroed struct. */
MM_API void mm_source_input_clear(mm_source_input *in);

/* paths: npaths inputs (one path may be a list file).  top: the topology
 * for a trajectory (required then, ignored otherwise).  format: as in mm_read. */
MM_API int mm_source_open(const char *const *paths, size_t npaths, const char *top,
                   const char *format, mm_source **out, mm_err *err);

/* Number of frames (of the range, when one was set). */
MM_API size_t mm_source_nframes(const mm_source *s);

/* Restricts the source to frames start, start + step, ... up to stop
 * (1-based, inclusive, as --frame counts; stop 0 or past the end means the
 * last frame).  Frame k of the source is then frame start + k * step of
 * the input (MDAnalysis' u.trajectory[start - 1:stop:step]); nothing is
 * read until a frame is asked for.  Errors: MM_EINVAL (start past the end,
 * stop before start, start or step below 1). */
MM_API int mm_source_set_range(mm_source *s, long start, long stop, long step, mm_err *err);

/* The 0-based frame of the input that frame k of the range is. */
MM_API size_t mm_source_input_frame(const mm_source *s, size_t k);

/* Fills *out (see mm_source_summary; the first DCD frame is read for its
 * box).  Returns MM_OK. */
MM_API int mm_source_info(const mm_source *s, mm_source_summary *out);

/* NULL, or what the input says against itself that was not an error (a
 * trajectory's cut last frame, a DCD's wrong header frame count; see
 * formats/dcd.h, formats/xtc.h, formats/trr.h), for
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
/* Adds st to those counts: what unwrapping did to frames handed out by a
 * copy of s elsewhere (another MPI rank's), so the totals are the run's. */
MM_API void mm_source_pbc_add(mm_source *s, const mm_pbc_stats *st);

/* NULL, or a sentence about the bonds a residue topology says exist that
 * are stretched past 4 Å in the first frame handed out without a box
 * (mm_pbc_stretched): molecules broken across a box the input does not
 * give.  Owned by s. */
MM_API const char *mm_source_stretched(const mm_source *s);

/* Releases s and every molecule it read (frames lent from it become invalid); accepts NULL. */
MM_API void mm_source_free(mm_source *s);

/* The summary of a trajectory file read alone, without its topology (a
 * DCD; format, frames, atoms, box, clock).  Errors: MM_EINVAL (not a
 * trajectory), those of the reader. */
MM_API int mm_source_trajectory_info(const char *path, mm_source_summary *out, mm_err *err);

/* 1 when path is a DCD file (by its magic bytes, or its extension when it
 * cannot be read twice). */
MM_API int mm_source_is_dcd(const char *path);

/* 1 when path names a trajectory that needs a topology: .dcd, .xtc, .trr
 * (by its extension). */
MM_API int mm_source_is_trajectory(const char *path);

/* The trajectory's format ("DCD", "XTC", "TRR"), or NULL for other sources. */
MM_API const char *mm_source_trajectory_format(const mm_source *s);

#ifdef __cplusplus
}
#endif

#endif
