/* core/tracking.h — the tracking pipeline: frames' spheres analysed in
 * parallel (core/track.h stage 1), their lining atoms kept, the voids linked
 * into tracks (stage 2), all in one result object.
 *
 * Front ends (the CLI's `track` and `morph --track`, a binding) call
 * mm_tracking_spheres, or formats/source_track.h's mm_source_track for any
 * multi-frame input, and write the result with formats/report.h.
 *
 * Determinism: frames are analysed on all cores (OMP_NUM_THREADS when set)
 * but the result, and the error when frames fail, do not depend on the
 * number of threads: when several frames fail, the error reported is the
 * lowest frame's, prefixed with that frame's label.
 *
 * Indices: frames, voids and tracks are 0-based here; the reports number
 * them from 1.
 */
#ifndef MM_CORE_TRACKING_H
#define MM_CORE_TRACKING_H

#include "core/api.h"

#include <stddef.h>
#include <stdint.h>

#include "core/err.h"
#include "core/mol.h"
#include "core/morph.h"
#include "core/particles.h"
#include "core/select.h"
#include "core/spheres.h"
#include "core/track.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One analysed frame: its summary, a label for reports, and per void copies
 * of its lining atoms (so the frame's molecule can be dropped).  Owns all. */
typedef struct mm_tracking_frame {
    mm_frame_topo *topo;
    char label[256];
    double time_ps;        /* simulation time of the frame, when has_time */
    int has_time;
    mm_atom **lining;      /* lining[v]: topo->voids[v].n_lining atoms, in lining order */
} mm_tracking_frame;

/* What the reports need of a track beyond mm_track, gathered as the frames
 * pass (so that they need not be kept). */
/* A split or merge joins two tracks into one family only when both are
 * present in MM_TRACKING_KIN_FRAMES frames or more and the residues that
 * lined them (in any frame) overlap by a Jaccard index |A ∩ B| / |A ∪ B|
 * of MM_TRACKING_KIN_JACCARD or more. */
#define MM_TRACKING_KIN_FRAMES 3
#define MM_TRACKING_KIN_JACCARD 0.5

typedef struct mm_tracking_track_info {
    mm_atom *residues;     /* one atom per residue that lined it in any frame,
                              ordered by chain, number and insertion code */
    size_t n_residues, cap_residues;
    double first_centre[3]; /* where its first void was (Å) */
    double volume_sum;     /* its voids' volumes summed over the frames */
    double min_volume;     /* its smallest void's volume */
    int seen;              /* 1 once a void of it has been gathered */
    double persistence_sum; /* its voids' persistence summed over the frames */
    double ms_min_volume, ms_max_volume; /* its voids' MS volumes' range */
    /* Filled when the run finishes: significance = presence (fraction of
     * frames with a void of it) x mean SA volume (Å³) x mean persistence
     * (Å, mm_void_summary.persistence: the mean keeps memory O(1) per track
     * while streaming, where a median would hold every frame's value, and a
     * max would let one frame decide); rank 1 is the most significant (ties: lower
     * id); family: the 0-based cavity family, the tracks joined by splits
     * and merges between tracks of comparable size (MM_TRACKING_KIN_*),
     * numbered by their best rank. */
    double significance;
    size_t rank;
    size_t family;
} mm_tracking_track_info;

/* A tracking result: owns its frames (none when streamed: frames is NULL
 * and nframes counts what passed), its tracks, their info and its source
 * name. */
typedef struct mm_tracking_result {
    char *source;          /* the name reports give the input */
    double probe;          /* Å added to every radius */
    double overlap;        /* the mm_track_opts.overlap used */
    size_t nframes;
    mm_tracking_frame *frames;
    mm_tracks *tracks;
    mm_tracking_track_info *info; /* tracks->n entries */
    long betti_min[3], betti_max[3]; /* over the frames (0 when none) */
    int timed;             /* some frame has a time */
    size_t n_families;     /* cavity families (see mm_tracking_track_info) */
    size_t gap;            /* the mm_track_opts.gap and .jaccard used */
    double jaccard;
} mm_tracking_result;

/* Tracking one frame at a time in memory O(atoms + tracks): each frame,
 * analysed and kept (mm_tracking_frame_analyze or _keep), is linked
 * (mm_track_linker), its track info gathered, and handed to sink(ctx, r,
 * f, k) with r the result so far (tracks not yet filled in) and k its
 * 0-based index; a non-zero return from the sink stops the run with that
 * status.  The frame is borrowed: it must stay valid until the next add or
 * the finish, then the caller may free it.  sink may be NULL. */
typedef int (*mm_tracking_sink)(void *ctx, const mm_tracking_result *r, const mm_tracking_frame *f,
                                size_t k, mm_err *err);
typedef struct mm_tracking_stream mm_tracking_stream;
MM_API int mm_tracking_stream_create(const char *source, double probe, const mm_track_opts *to,
                                     mm_tracking_sink sink, void *ctx, mm_tracking_stream **out,
                                     mm_err *err);
MM_API int mm_tracking_stream_add(mm_tracking_stream *s, mm_tracking_frame *f, mm_err *err);
/* The result (frames NULL; the caller's, mm_tracking_result_free) into
 * *out; s must still be freed. */
MM_API int mm_tracking_stream_finish(mm_tracking_stream *s, mm_tracking_result **out, mm_err *err);
MM_API void mm_tracking_stream_free(mm_tracking_stream *s);

/* One identity key (mm_track_atom_key) per selected atom into *out (caller
 * frees). */
MM_API int mm_tracking_keys(const mm_mol *m, const mm_selection *sel, uint64_t **out, mm_err *err);

/* Analyses frame i (spheres sph[i], identity keys keys[i], which may be
 * NULL) into out[i].topo for i < n, in parallel.  When frames fail, the
 * lowest failing frame's error is returned, prefixed with its label
 * (labels[i], or "frame i+1" when labels is NULL); out[] then holds what
 * did succeed (free it with mm_tracking_frame_free). */
MM_API int mm_tracking_analyze(mm_spheres *const *sph, const uint64_t *const *keys,
                        const char *const *labels, size_t n, mm_tracking_frame *out,
                        mm_err *err);

/* mm_tracking_analyze for spheres whose radii include a probe of radius
 * `probe` (Å, at most every radius): also fills each void's ms_volume and
 * ms_area (mm_track_analyze_probe).  mm_tracking_analyze is this with 0. */
MM_API int mm_tracking_analyze_probe(mm_spheres *const *sph, const uint64_t *const *keys,
                                     const char *const *labels, size_t n, double probe,
                                     mm_tracking_frame *out, mm_err *err);

/* Labels f and copies the lining atoms of every void of f->topo from
 * (m, sel): lining sphere i is selected atom i. */
MM_API int mm_tracking_frame_keep(mm_tracking_frame *f, const mm_mol *m, const mm_selection *sel,
                           const char *label, mm_err *err);

/* The same from the selected atoms alone: lining sphere i is atoms[i]. */
MM_API int mm_tracking_frame_keep_atoms(mm_tracking_frame *f, const mm_atom *atoms,
                                        const char *label, mm_err *err);

/* The voids of one structure: identity keys, analysis and lining atoms of
 * the spheres sph of (m, sel) into *out (labelled label; zeroed first).  On
 * failure *out holds nothing to free beyond mm_tracking_frame_free. */
MM_API int mm_tracking_frame_analyze(const mm_spheres *sph, const mm_mol *m, const mm_selection *sel,
                              const char *label, mm_tracking_frame *out, mm_err *err);

/* Frees what f owns and zeroes it; accepts NULL. */
MM_API void mm_tracking_frame_free(mm_tracking_frame *f);

/* Links nf analysed and kept frames into a result that takes them over
 * (the frames array itself must come from malloc; it is freed with the
 * result, also on failure). */
MM_API int mm_tracking_link(mm_tracking_frame *frames, size_t nf, const char *source, double probe,
                     const mm_track_opts *to, mm_tracking_result **out, mm_err *err);

/* Tracks nf frames of spheres sharing one atom list (m, sel; keys: one per
 * sphere, may be NULL), frames labelled "frame 1", "frame 2", ...; the
 * radii include the probe `probe` (Å), which also gives the voids' MS
 * volumes (mm_tracking_analyze_probe). */
MM_API int mm_tracking_spheres(mm_spheres *const *sph, size_t nf, const uint64_t *keys,
                        const mm_mol *m, const mm_selection *sel, const char *source,
                        double probe, const mm_track_opts *to, mm_tracking_result **out,
                        mm_err *err);

/* Voids along a morph: every frame of r as spheres (r->r's radii when set,
 * else p->ra), identified by p's atom records (hierarchy spheres "S"/"SPH"
 * by particle index).  Source name "morph". */
MM_API int mm_tracking_particles(const mm_particles *p, const mm_morph_result *r, double probe,
                          const mm_track_opts *to, mm_tracking_result **out, mm_err *err);

/* The identity keys of p's particles, as mm_tracking_particles takes
 * them, into *out (the caller frees). */
MM_API int mm_tracking_particle_keys(const mm_particles *p, uint64_t **out, mm_err *err);

/* One frame of a morph for a stream (mm_tracking_stream_add): p's
 * particles at xyz (3 p->n Å), radii r (p->n, or NULL: p->ra) each grown by
 * grow Å, analysed with probe `probe` for the MS model (mm_track_analyze_probe),
 * lining atoms p's; keys from mm_tracking_particle_keys.  *out is zeroed
 * first; on failure it holds nothing (mm_tracking_frame_free). */
MM_API int mm_tracking_particles_frame(const mm_particles *p, const uint64_t *keys,
                                       const double *xyz, const double *r, double grow,
                                       double probe, const char *label, mm_tracking_frame *out,
                                       mm_err *err);

MM_API void mm_tracking_result_free(mm_tracking_result *r);

#ifdef __cplusplus
}
#endif

#endif
