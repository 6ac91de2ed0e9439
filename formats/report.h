/* formats/report.h — the reports every front end writes: JSON for a void,
 * the lining residues as text, the void pseudo-atoms written after the
 * protein in a PDB file, the tracking report (JSON, CSV, text, PDB) of an
 * mm_tracking_result and the JSON report of a morph.
 *
 * Numbering: reports number frames, voids and tracks from 1 (the library
 * from 0).  Units: Å, Å², Å³.  Ownership: a returned json_t is the caller's
 * (json_decref); writers write to a caller-owned FILE* and never close it.
 */
#ifndef MM_FORMATS_REPORT_H
#define MM_FORMATS_REPORT_H

#include "core/api.h"
#include "core/pbc.h"

#include <jansson.h>
#include <stdint.h>
#include <stdio.h>

#include "core/domains.h"
#include "core/err.h"
#include "core/geomorph.h"
#include "core/match.h"
#include "core/mol.h"
#include "core/morph.h"
#include "core/particles.h"
#include "core/select.h"
#include "core/track.h"
#include "core/tracking.h"

#ifdef __cplusplus
extern "C" {
#endif

/* {"id", ["track",] "volume", "area", "clearance", "center", "atoms",
 * "lining_residues"}; lining holds v->n_lining atoms in lining order;
 * track < 0 leaves it out. */
MM_API json_t *mm_report_void_json(const mm_atom *lining, const mm_void_summary *v, int id, long track);

/* "ILE 52, VAL 54, ..." for the residues of lining (v->n_lining atoms in
 * lining order), into buf. */
MM_API void mm_report_lining_residues(const mm_atom *lining, const mm_void_summary *v, char *buf,
                               size_t size);

/* A void pseudo-atom: HETATM, residue VOI, chain V, residue number id,
 * radius in the B-factor column, occupancy occ. */
MM_API void mm_report_void_atom(mm_atom *a, int id, const double *centre, double radius, double occ);

/* A JSON string of s as valid UTF-8: every byte that does not begin a
 * well-formed UTF-8 sequence (a Latin-1 chain name, a stray control byte of
 * a damaged file) becomes U+FFFD, so one odd name never makes jansson drop
 * the object it sits in.  NULL s gives "".  New reference (caller owns). */
MM_API json_t *mm_report_text(const char *s);

/* Dumps o as indented JSON (keys in insertion order) to f; 0 or -1 on a
 * write error. */
MM_API int mm_report_dump(json_t *o, FILE *f);

/* What unwrapping across the periodic box did (core/pbc.h), as the object
 * {"molecules": N, "atoms": N, "frames": N} that a report carries under
 * "unwrapped" when molecules were made whole; NULL on allocation failure. */
MM_API json_t *mm_report_pbc_json(const mm_pbc_stats *st);

/* The voids of one structure (tf from mm_tracking_frame_analyze, or
 * mm_track_analyze_probe + mm_tracking_frame_keep for the MS model; path
 * names it): {"file", "atoms", "probe", "betti", "voids": [void JSON]}, each
 * void also with both models named: "sa_volume", "sa_area" (the probe
 * centre's space, = "volume", "area") and "ms_volume", "ms_area" (the space
 * the probe sweeps); NULL when out of memory. */
MM_API json_t *mm_report_voids_json(const char *path, const mm_tracking_frame *tf, double probe);

/* The same as a table: first what was counted ("voids that hold a 1.4 Å
 * probe: 3"), the Betti numbers, one line per void with its SA and MS
 * volume and area; 0 or -1 on a write error. */
MM_API int mm_report_voids_write_text(FILE *f, const char *path, const mm_tracking_frame *tf,
                               double probe);

/* The selected atoms of m, then one pseudo-atom per void of t (see
 * mm_report_void_atom; radius of equal volume, serials after the atoms').
 * MM_OK, MM_ENOMEM, or the PDB writer's error. */
MM_API int mm_report_voids_write_pdb(FILE *f, const mm_mol *m, const mm_selection *sel,
                              const mm_frame_topo *t, mm_err *err);
/* The same as mmCIF (formats/cif.h). */
MM_API int mm_report_voids_write_cif(FILE *f, const mm_mol *m, const mm_selection *sel,
                              const mm_frame_topo *t, mm_err *err);

/* The tracking report as JSON: {"source", "probe", "overlap",
 * "frames_count", "frames": [{"frame", "label", "betti", "voids"}],
 * "tracks": [{"id", "first", "last", "frames_present", "max_volume",
 * "events", "lining_residues"}]}; NULL when out of memory. */
MM_API json_t *mm_report_tracking_json(const mm_tracking_result *r);

/* The tracking report written to f: JSON (as above, indented), CSV (one
 * row per void per frame) or a text summary (one line per track).  0, or
 * -1 on a write error or when out of memory. */
MM_API int mm_report_tracking_write_json(const mm_tracking_result *r, FILE *f);
MM_API int mm_report_tracking_write_csv(const mm_tracking_result *r, FILE *f);
MM_API int mm_report_tracking_write_text(const mm_tracking_result *r, FILE *f);

/* One MODEL per frame with one pseudo-atom per track: where the track's
 * void is in that frame (the largest, if it has several; radius of equal
 * volume in the B-factor), or parked where it was last seen with occupancy
 * 0.  MM_OK, MM_ENOMEM, MM_EIO. */
MM_API int mm_report_tracking_write_pdb(const mm_tracking_result *r, FILE *f, mm_err *err);
/* The same as mmCIF, one model per frame in one atom_site loop. */
MM_API int mm_report_tracking_write_cif(const mm_tracking_result *r, FILE *f, mm_err *err);

/* One frame's object of the tracking JSON ({"frame", "label", ["time_ps",]
 * "betti", "voids"}; k 0-based); NULL when out of memory. */
MM_API json_t *mm_report_tracking_frame_json(const mm_tracking_frame *fr, size_t k);

/* The tracking report written as the frames come, in memory independent of
 * their number: begin with the report's stream out (format 'j', 'c' or
 * 't'; NULL: no report) and the pseudo-atoms' pdb (NULL: none; cif 1 for
 * mmCIF), and the head's source, probe, overlap and frame count; then
 * mm_report_track_frame for every linked frame in order (k 0-based); then
 * mm_report_track_end with the finished result (frames not needed; pbc may
 * be NULL: the JSON gets "unwrapped" when it made molecules whole).  JSON
 * frames are written at once; CSV rows and PDB models go through temporary
 * files (the CSV header depends on every frame's times, a model holds every
 * track).  The output is byte for byte that of mm_report_tracking_write_*.
 * Errors: MM_EIO, MM_ENOMEM, the PDB writer's.  The streams stay the
 * caller's; mm_report_track_free accepts NULL. */
typedef struct mm_report_track_writer mm_report_track_writer;
/* What the text summary shows: the `top` most significant tracks (default
 * 5) whose largest void reaches min_volume Å³ (default 0) and that are
 * present in at least min_frames frames (default 1).  JSON and CSV keep
 * every track. */
typedef struct mm_report_track_opts {
    size_t top;
    double min_volume;
    size_t min_frames;
} mm_report_track_opts;
MM_API void mm_report_track_opts_default(mm_report_track_opts *o);
/* ro may be NULL (defaults). */
MM_API int mm_report_track_begin(FILE *out, int format, FILE *pdb, int cif, const char *source,
                                 double probe, double overlap, size_t nframes,
                                 const mm_report_track_opts *ro, mm_report_track_writer **w,
                                 mm_err *err);
MM_API int mm_report_track_frame(mm_report_track_writer *w, const mm_tracking_frame *fr, size_t k,
                                 mm_err *err);
MM_API int mm_report_track_end(mm_report_track_writer *w, const mm_tracking_result *r,
                               const mm_pbc_stats *pbc, mm_err *err);
MM_API void mm_report_track_free(mm_report_track_writer *w);

/* The lineage of the cavity families of r as Graphviz DOT: one node per
 * track of a family of two or more, one edge per split (from the track
 * that split to the new one) and per merge (from the track that merged
 * into the one that absorbed it), labelled with the frame.  0 or -1. */
MM_API int mm_report_track_write_dot(const mm_tracking_result *r, FILE *f);

/* Seconds per stage of a morph beyond the match's own: hierarchies built
 * for the progressive morph (added to the match's), frames, writing, total. */
typedef struct mm_morph_times {
    double hierarchy, frames, writing, total;
} mm_morph_times;

/* The morph report of inputs named a and b: match, transform, RMSDs,
 * counts, deviations, "progressive" when g is given (the geomorph's
 * levels), "timing" when t is given, and the pairs (0-based sphere
 * indices).  NULL when out of memory. */
MM_API json_t *mm_report_morph(const char *a, const char *b, const mm_match_result *r,
                        const mm_morph_result *m, const mm_particles *p,
                        const mm_geomorph_result *g, const mm_morph_times *t);

/* The domains and hinges of a morph (core/domains.h) as JSON (a new
 * reference) and as text lines; atoms are the particles' records (residue
 * names and numbers).  The text writer returns -1 on a write error. */
MM_API json_t *mm_report_domains_json(const mm_domains_result *d, const mm_atom *atoms);
MM_API int mm_report_domains_write_text(FILE *f, const mm_domains_result *d, const mm_atom *atoms);

#ifdef __cplusplus
}
#endif

#endif
