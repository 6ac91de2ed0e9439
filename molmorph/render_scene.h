/* molmorph/render_scene.h — what `render` and `view` share: the frames of a
 * source turned into the layers of one viz/scene, a frame at a time.
 *
 * Spheres are coloured by element (CPK), chain, matched pair, hierarchy
 * level or void lining; the style draws them as spheres, as the zero
 * alpha-shape skeleton (edges and triangles from core/alpha, with small balls
 * at the vertices) or both (translucent spheres over the skeleton).  With a
 * level of detail K > 0 the spheres of hierarchy level K stand in for the
 * atoms; for a trajectory the hierarchy of its first shown frame is refitted
 * to every later frame (same tree, enclosing spheres recomputed), so level K
 * has the same spheres in every frame.  Colour `void` runs the void analysis
 * on every frame: lining atoms opaque-ish and gold, the other atoms a faint
 * ghost, one pseudo-sphere of equal volume per void.
 *
 * One camera for the whole trajectory: mm_cli_rscene_fit collects the spheres of
 * the given frames (beyond 4 million spheres, of every k-th frame and the
 * last), and the first mm_cli_rscene_show fits the camera to all of
 * them (the best view from their principal axes) and freezes it.
 *
 * Ownership: mm_cli_rscene_open returns a handle the caller releases with
 * mm_cli_rscene_free (accepts NULL); it owns the source, the current frame, the
 * hierarchy and the scene, which mm_cli_rscene_scene lends.  Creating it needs no
 * X display; the first render does (mm_cli_rscene_display_start).
 */
#ifndef MM_RENDER_SCENE_H
#define MM_RENDER_SCENE_H

#include <stddef.h>

#include "molmorph/cli.h"
#include "viz/scene.h"
#include "viz/xvfb.h"

enum { MM_CLI_RCOLOR_ELEMENT = 0, MM_CLI_RCOLOR_CHAIN, MM_CLI_RCOLOR_MATCH, MM_CLI_RCOLOR_LEVEL, MM_CLI_RCOLOR_VOID,
       MM_CLI_RCOLOR_RAINBOW, MM_CLI_RCOLOR_DOMAIN };
enum { MM_CLI_RSTYLE_SPHERES = 0, MM_CLI_RSTYLE_SKELETON, MM_CLI_RSTYLE_BOTH, MM_CLI_RSTYLE_CARTOON };

typedef struct mm_cli_rscene_opts {
    int color;              /* MM_RCOLOR_* */
    int style;              /* MM_RSTYLE_* */
    int view;               /* MM_VIEW_* */
    int lod;                /* hierarchy level shown first; 0 = atoms */
    const char *report;     /* morph report for --color match or domain, or NULL */
    char side;              /* 'a' or 'b': which input of the report */
    int width, height;
    int interactive;        /* 1: a scene for mm_scene_interact */
    int need_levels;        /* 1: build the hierarchy up front (LOD slider) */
    int antialias;          /* 1: FXAA (render turns it on for GIFs) */
    int radii_bfactor;      /* 1: radii from the B-factor column where > 0
                               (a `morph --progressive` trajectory) */
    int side_by_side;       /* 1: two inputs A, B; A is fitted onto B (the
                               report's pairs, else atoms of the same chain,
                               residue and name) and, with --color match and
                               --report, coloured as side a, B as side b */
    int cavities;           /* 1: every void and tunnel as a translucent
                               surface of the space the probe sweeps, with
                               an id label; tunnels with their centreline
                               and a ball at the bottleneck */
    double cav_probe;       /* Å: the probe of --cavities (> 0) */
} mm_cli_rscene_opts;

/* element, spheres, best view, 800x600, side a. */
void mm_cli_rscene_opts_default(mm_cli_rscene_opts *o);

/* Parses the shared option values (--color, --style, --view, --size) into
 * o; returns 0, or prints a usage error for cmd and returns -1. */
int mm_cli_rscene_option(const char *cmd, int opt, const char *arg, mm_cli_rscene_opts *o);

/* Long options the parser above handles (characters c, s, v, S, L, R, A). */
#define MM_CLI_RSCENE_LONGOPTS                                    \
    {"color", required_argument, NULL, 'c'},                  \
    {"colour", required_argument, NULL, 'c'},                 \
    {"style", required_argument, NULL, 's'},                  \
    {"view", required_argument, NULL, 'v'},                   \
    {"size", required_argument, NULL, 'S'},                   \
    {"lod", required_argument, NULL, 'L'},                    \
    {"report", required_argument, NULL, 'R'},                 \
    {"side", required_argument, NULL, 'A'}

#define MM_CLI_RSCENE_HELP                                                              \
    "  --color C          element (CPK, default), chain, rainbow (blue to red along\n"  \
    "                     each chain), match (matched pairs share a colour, a\n"      \
    "                     rainbow along the pairs: with --report R.json --side a|b\n"  \
    "                     for an input of the morph, without --report particle k\n"   \
    "                     of a morph = pair k), level (hierarchy level, with --lod),\n" \
    "                     void (lining atoms gold, other atoms faint, void\n"          \
    "                     pseudo-spheres magenta), domain (the rigid domains of a\n"   \
    "                     `morph --domains --report R.json`, with --report)\n"         \
    "  --style S          spheres (default), skeleton (zero alpha-shape edges and\n"    \
    "                     triangles), both, or cartoon (backbone ribbon: helices,\n"   \
    "                     strands, coil; ligands and other hetero atoms as spheres)\n" \
    "  --lod K            show hierarchy level K's spheres instead of the atoms\n"      \
    "  --report R.json    a `molmorph morph --report` for --color match\n"              \
    "  --side a|b         which input of the morph FILE is (default a)\n"               \
    "  --view V           x, y, z or best (default: along the least spread axis)\n"     \
    "  --size WxH         image or window size in pixels (default 800x600)\n"

/* Checks option combinations that need no input; 0 or a usage error (-1). */
int mm_cli_rscene_check(const char *cmd, const mm_cli_rscene_opts *o);

typedef struct mm_cli_rscene mm_cli_rscene;

/* Opens the source (npaths inputs, as `molmorph track` takes them), reads the
 * report and loads the first frame, so that bad input fails here, before any
 * X server starts.  On failure prints the message and returns the exit code;
 * on success returns 0 and the caller owns *out. */
int mm_cli_rscene_open(const char *cmd, const char *const *paths, size_t npaths,
                   const mm_cli_input_opts *in, const mm_cli_rscene_opts *o, mm_cli_rscene **out);

size_t mm_cli_rscene_nframes(const mm_cli_rscene *r);

/* Levels of the hierarchy (builds it on the current frame when needed). */
int mm_cli_rscene_nlevels(mm_cli_rscene *r, size_t *n, mm_err *err);

/* Collects the spheres shown at level lod in frames[0..n-1] (0-based) for
 * the first show to frame the camera once for all of them. */
int mm_cli_rscene_fit(mm_cli_rscene *r, const size_t *frames, size_t n, int lod, mm_err *err);

/* Shows frame k (0-based) at level lod (clamped to the hierarchy). */
int mm_cli_rscene_show(mm_cli_rscene *r, size_t k, int lod, mm_err *err);

/* The source label of the frame shown last ("file" or "file#frame"). */
const char *mm_cli_rscene_label(const mm_cli_rscene *r);

/* The frame and level shown last. */
size_t mm_cli_rscene_current_frame(const mm_cli_rscene *r);
int mm_cli_rscene_current_lod(const mm_cli_rscene *r);

mm_scene *mm_cli_rscene_scene(mm_cli_rscene *r);

/* What sphere `index` of scene layer `layer` is, in words ("chain A residue
 * LYS 52 atom CA serial 412 ..."), into buf.  0, or -1 when the layer is not
 * one of the atom layers. */
int mm_cli_rscene_describe(const mm_cli_rscene *r, int layer, size_t index, char *buf, size_t size);

void mm_cli_rscene_free(mm_cli_rscene *r);

/* Starts a private Xvfb large enough for width x height when DISPLAY is
 * unset (see viz/xvfb.h); pair with mm_xvfb_stop. */
int mm_cli_rscene_display_start(mm_xvfb *x, int width, int height, mm_err *err);

/* A progress bar on stderr: "LABEL [####    ] done/total frames". */
void mm_cli_rscene_progress(const char *label, size_t done, size_t total, int show);

#endif
