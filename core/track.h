/* core/track.h — voids per frame and their tracks across frames.
 *
 * Two stages, kept apart so that frames can be spread over threads (or,
 * later, over MPI ranks) without touching the per-frame code:
 *
 *  1. mm_track_analyze: one frame's spheres → an mm_frame_topo summary:
 *     β0/β1/β2, every void (volume, area, centre, clearance, lining spheres
 *     and their identity keys, its tetrahedra), and what is needed to ask
 *     later whether a point of that frame lies in a void, inside the union
 *     or in the exterior.  Depends on nothing but the frame.
 *  2. mm_track_link: one sequential pass over the summaries that links voids
 *     into tracks by lining overlap and records events.
 *
 * Lining identity: each sphere carries a 64-bit key naming its atom (chain,
 * residue number, insertion code, atom name), so frames with different atom
 * lists (an ensemble of crystal structures) still compare.  A void continues
 * a track when the overlap coefficient |L ∩ L'| / min(|L|, |L'|) of the two
 * lining key sets reaches `overlap` (default 0.5: most of the smaller
 * lining is shared).
 *
 * Ownership: summaries own their arrays (mm_frame_topo_free); an
 * mm_tracks owns its tracks and events (mm_tracks_free); neither keeps
 * pointers to the other or to the spheres.
 */
#ifndef MM_CORE_TRACK_H
#define MM_CORE_TRACK_H

#include <stddef.h>
#include <stdint.h>

#include "core/api.h"
#include "core/err.h"
#include "core/spheres.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_track_opts {
    double overlap;      /* lining overlap to continue a track, default 0.5 */
    size_t reopen_gap;   /* frames a track may stay away (opened or vanished)
                            and still come back (default: any) */
    size_t gap;          /* hysteresis: frames any ended track (also one
                            that merged) may be missing and still continue
                            when a void has nearly its lining (default 3) */
    double jaccard;      /* |L ∩ L'| / |L ∪ L'| that counts as nearly the
                            same lining for `gap` (default 0.5) */
} mm_track_opts;

/* Fills *o with the defaults (overlap 0.5, any reopen gap, gap 3 frames at
 * Jaccard 0.5). */
MM_API void mm_track_opts_default(mm_track_opts *o);

typedef struct mm_void_summary {
    double volume, area, clearance;  /* Å³, Å², Å (as mm_void) */
    double centre[3];                /* Å */
    size_t n_lining;
    size_t *lining;      /* sphere indices of the frame, ascending */
    uint64_t *keys;      /* identity keys of the lining, ascending, unique */
    size_t n_keys;
    size_t n_tets;
    double *tets;        /* 12 * n_tets corner coordinates (Å) */
    size_t track;        /* 0-based track id, filled by mm_track_link */
    double ms_volume, ms_area;  /* Å³, Å²: molecular-surface model (as
                                   mm_void; = volume, area at probe 0) */
    double persistence;  /* Å of probe radius the void survives above the
                            probe: `molmorph cavities`' fills_at_probe −
                            probe, the death of its class in the weighted
                            alpha filtration of the same triangulation
                            (core/persist.h), found from its own cells */
} mm_void_summary;

typedef struct mm_frame_topo {
    long betti[3];
    size_t n_spheres;
    size_t n_voids;
    mm_void_summary *voids;  /* void k is void k of the frame's mm_topology */
    double *xyz, *r;     /* the frame's spheres, for point queries */
    uint64_t *keys;      /* per sphere */
} mm_frame_topo;

/* Analyses one frame's spheres (coordinates and radii in Å).  keys: s->n
 * identity keys, one per sphere (may be NULL: the sphere index is the key);
 * borrowed.  *out is the caller's, set only on success
 * (mm_frame_topo_free); it copies the spheres it needs.  Errors: those of
 * mm_alpha_create and mm_voids_compute. */
MM_API int mm_track_analyze(const mm_spheres *s, const uint64_t *keys, mm_frame_topo **out,
                     mm_err *err);
/* mm_track_analyze for spheres that include a probe of radius `probe`
 * (Å): also fills ms_volume, ms_area (mm_voids_compute_probe). */
MM_API int mm_track_analyze_probe(const mm_spheres *s, const uint64_t *keys, double probe,
                                  mm_frame_topo **out, mm_err *err);

/* Releases f, its voids and their arrays; accepts NULL. */
MM_API void mm_frame_topo_free(mm_frame_topo *f);

/* Where point p (Å) lies in frame f: MM_WHERE_UNION (inside a ball), a void
 * index (>= 0) or MM_WHERE_EXTERIOR. */
enum { MM_WHERE_UNION = -1, MM_WHERE_EXTERIOR = -2 };
MM_API long mm_frame_topo_locate(const mm_frame_topo *f, const double p[3]);

enum {
    MM_EVENT_APPEARS,    /* a void no earlier track accounts for */
    MM_EVENT_VANISHES,   /* gone: its place is now inside the union */
    MM_EVENT_OPENS,      /* gone: its place is now part of the exterior */
    MM_EVENT_CLOSES,     /* back after opening */
    MM_EVENT_SPLITS,     /* a part left to start track `other` */
    MM_EVENT_SPLIT_FROM, /* began as a part of track `other` */
    MM_EVENT_MERGES,     /* joined track `other` and ended */
    MM_EVENT_ABSORBS,    /* track `other` merged into this one */
    MM_EVENT_REAPPEARS   /* back after vanishing (same lining) */
};

typedef struct mm_track_event {
    size_t frame;        /* 0-based */
    int type;
    size_t other;        /* the other track, or (size_t)-1 */
} mm_track_event;

typedef struct mm_track {
    size_t id;           /* 0-based, in order of first appearance */
    size_t first, last;  /* frames (0-based) of its first and last void */
    size_t n_present;    /* frames in which it has a void */
    double max_volume;
    size_t n_events;
    mm_track_event *events;
} mm_track;

typedef struct mm_tracks {
    size_t n;
    mm_track *tracks;
} mm_tracks;

/* Links the voids of nframes summaries (in frame order; borrowed, but every
 * void's `track` is set) into tracks.  o may be NULL (defaults).  *out is
 * the caller's, set only on success (mm_tracks_free).  Errors: MM_ENOMEM. */
MM_API int mm_track_link(mm_frame_topo **frames, size_t nframes, const mm_track_opts *o,
                  mm_tracks **out, mm_err *err);

/* The same, one frame at a time, so that a trajectory of any length is
 * linked in memory O(atoms + tracks): the linker keeps of each track a copy
 * of its last void's keys and centre, and of the frames only the last one
 * added, which is borrowed: frame f passed to mm_track_linker_add must stay
 * valid until the next add or mm_track_linker_finish.  Every void of f has
 * its `track` set when add returns.  Linking all frames one by one gives
 * exactly mm_track_link's tracks.  o may be NULL (defaults); it is copied.
 * Errors: MM_ENOMEM (the linker is then unusable; free it). */
typedef struct mm_track_linker mm_track_linker;
MM_API int mm_track_linker_create(const mm_track_opts *o, mm_track_linker **out, mm_err *err);
MM_API int mm_track_linker_add(mm_track_linker *L, mm_frame_topo *f, mm_err *err);
/* Track id so far (borrowed, valid until the next add), NULL past the end. */
MM_API const mm_track *mm_track_linker_track(const mm_track_linker *L, size_t id);
/* The number of tracks so far. */
MM_API size_t mm_track_linker_count(const mm_track_linker *L);
/* Moves the tracks into *out (the caller's, mm_tracks_free); L is then
 * empty of events but must still be freed. */
MM_API int mm_track_linker_finish(mm_track_linker *L, mm_tracks **out, mm_err *err);
/* Releases L (never the frames it saw); accepts NULL. */
MM_API void mm_track_linker_free(mm_track_linker *L);

/* Releases t, its tracks and their events; accepts NULL. */
MM_API void mm_tracks_free(mm_tracks *t);

/* The name of an MM_EVENT_* type ("appears", ...; a static string). */
MM_API const char *mm_track_event_name(int type);

/* The identity key of an atom: FNV-1a over chain, residue number, icode and
 * name. */
MM_API uint64_t mm_track_atom_key(const char *chain, int resseq, char icode, const char *name);

#ifdef __cplusplus
}
#endif

#endif
