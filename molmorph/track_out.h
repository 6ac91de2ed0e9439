/* molmorph/track_out.h — the tracking report: per-frame results that keep
 * what the report needs of each frame's atoms (so the frames themselves can
 * be dropped), and the JSON, CSV, text and PDB writers.  Shared by
 * `molmorph track` and `molmorph morph --track`. */
#ifndef MM_TRACK_OUT_H
#define MM_TRACK_OUT_H

#include <stdio.h>

#include "core/mol.h"
#include "core/select.h"
#include "core/track.h"

typedef struct mm_track_frame {
    mm_frame_topo *topo;
    char label[256];
    mm_atom **lining;      /* per void: its lining atoms (copies) */
} mm_track_frame;

/* Copies the lining atoms of every void of f->topo from (m, sel). */
int mm_track_frame_keep(mm_track_frame *f, const mm_mol *m, const mm_selection *sel,
                        const char *label, mm_err *err);

void mm_track_frame_free(mm_track_frame *f);

typedef struct mm_track_report {
    const char *source;
    double probe, overlap;
    size_t nframes;
    mm_track_frame *frames;
    const mm_tracks *tracks;
} mm_track_report;

int mm_track_write_json(const mm_track_report *r, FILE *f);
int mm_track_write_csv(const mm_track_report *r, FILE *f);
int mm_track_write_text(const mm_track_report *r, FILE *f);
int mm_track_write_pdb(const mm_track_report *r, FILE *f, mm_err *err);

/* Writes the PDB (when pdbpath) and the report (format 'j', 'c' or 't') to
 * outpath ('-' or NULL: stdout), each through a temporary file, and when
 * plotpath is given the chart of `molmorph plot` there. */
int mm_track_write_all(const mm_track_report *rep, const char *outpath, const char *pdbpath,
                       const char *plotpath, int format, mm_err *err);

/* 'j', 'c' or 't' from a file name's extension. */
int mm_track_format_of(const char *path);

/* Analyzes frame i (spheres sph[i], identity keys keys[i]) into out[i].topo
 * for i < n, on all cores (OMP_NUM_THREADS when set); the first error wins. */
int mm_track_analyze_frames(mm_spheres *const *sph, const uint64_t *const *keys, size_t n,
                            mm_track_frame *out, mm_err *err);

/* Links the tracks of nf analysed frames (with their lining atoms kept),
 * writes the outputs as mm_track_write_all does, and frees the frames'
 * contents (the array stays the caller's). */
int mm_track_finish(mm_track_frame *frames, size_t nf, const char *name, double probe,
                    const mm_track_opts *to, const char *outpath, const char *pdbpath,
                    const char *plotpath, int format, mm_err *err);

/* Tracks nf frames of spheres sharing one atom list (m, sel; keys per
 * sphere), analyzing frames in parallel, and writes the outputs. */
int mm_track_spheres(mm_spheres *const *sph, size_t nf, const uint64_t *keys, const mm_mol *m,
                     const mm_selection *sel, const char *name, double probe,
                     const mm_track_opts *to, const char *outpath, const char *pdbpath, int format,
                     mm_err *err);

struct mm_source;
struct mm_input_opts;

/* Analyzes every frame of src (in parallel chunks), links the tracks and
 * writes the report (format 'j' JSON, 'c' CSV, 't' text) and the PDB. */
int mm_track_source(struct mm_source *src, const char *name, const struct mm_input_opts *in,
                    const mm_track_opts *to, const char *outpath, const char *pdbpath,
                    const char *plotpath, int format, mm_err *err);

#endif
