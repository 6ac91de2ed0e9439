/* viz/scene.h — the VTK adapter: scenes of spheres, bonds, skeletons and
 * voids, rendered off screen to RGBA8 buffers.  The interactive window is
 * viz/session.h, the line charts viz/chart.h.
 *
 * Only arrays, ints and doubles cross this header; the scene is an opaque
 * handle.  mm_scene_create returns a scene the caller owns and releases with
 * mm_scene_free (which accepts NULL).  Every function copies the arrays it is
 * given, so the caller keeps ownership of them and may free them on return.
 * Output buffers (rgba) are the caller's: width*height*4 bytes, rows top to
 * bottom, 8 bits per channel, alpha 255.
 *
 * Rendering needs an X display (Debian's VTK 9.1 renders through GLX, with
 * software Mesa when there is no GPU); without DISPLAY, start a private one
 * with viz/xvfb.h first.
 *
 * What is drawn lives in layers, numbered from 0 in the order they are added:
 *  - sphere layers (atoms, hierarchy levels, void pseudo-spheres) are shaded
 *    sphere impostors (vtkMoleculeMapper's OpenGL path: exact silhouettes and
 *    depth; its speed in software GL: HACKING.md, "Algorithms"), with optional
 *    bonds (sticks between sphere pairs) that follow position updates;
 *  - skeleton layers draw a zero alpha-shape: edges as lines (or tubes) and
 *    triangles as translucent faces.
 *
 * Camera: mm_scene_frame points the camera along an axis or the best view and
 * fits the content (or given bounds).  Before the first frame call, a render
 * frames everything along MM_VIEW_BEST.  mm_scene_freeze_camera makes later
 * frame calls no-ops, so a trajectory keeps one view.
 */
#ifndef MM_VIZ_SCENE_H
#define MM_VIZ_SCENE_H

#include <stddef.h>

#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_scene mm_scene;

enum { MM_BG_WHITE = 0, MM_BG_BLACK = 1 };

/* Views: the camera sits on the positive axis looking at the centre (X and Y
 * with z up, Z with y up); BEST looks along the axis of least spread of the
 * sphere centres, with the axis of most spread horizontal. */
enum { MM_VIEW_X = 0, MM_VIEW_Y, MM_VIEW_Z, MM_VIEW_BEST };

/* Lights: one headlight following the camera, or a key/fill/back light kit. */
enum { MM_LIGHTS_HEADLIGHT = 0, MM_LIGHTS_KIT };

typedef struct mm_scene_opts {
    int width, height;   /* pixels; default 640x480 */
    int background;      /* MM_BG_WHITE (default) or MM_BG_BLACK */
    int parallel;        /* 1: orthographic projection; default 0 */
    double view_angle;   /* perspective vertical view angle, degrees (30) */
    double margin;       /* empty border around framed content, as a fraction
                            of the half-size (default 0.05) */
    int lights;          /* MM_LIGHTS_HEADLIGHT (default) or MM_LIGHTS_KIT */
    int offscreen;       /* 1 (default): never map a window; 0 for
                            mm_scene_interact */
    int depth_peeling;   /* 1 (default): correct order of translucent faces */
    int antialias;       /* 1: FXAA on the finished frame (smooth silhouettes
                            at a few ms per frame); default 0 */
} mm_scene_opts;

void mm_scene_opts_default(mm_scene_opts *o);

/* opts may be NULL (defaults).  No X connection is made until the first
 * render, so this succeeds without a display. */
int mm_scene_create(const mm_scene_opts *opts, mm_scene **out, mm_err *err);
void mm_scene_free(mm_scene *s);

/* Colours of a sphere layer: rgb8 (3n bytes) if given, else rgbf (3n floats in
 * [0,1]) if given, else `rgb` for every sphere. */
typedef struct mm_sphere_style {
    const unsigned char *rgb8;
    const float *rgbf;
    unsigned char rgb[3];
    double opacity;      /* 1 = opaque (default); below 1 blends */
    int pickable;        /* 1 (default): clicks report spheres of this layer */
} mm_sphere_style;

/* Opaque, pickable, light grey. */
void mm_sphere_style_default(mm_sphere_style *st);

/* Adds n >= 1 spheres (centres xyz[3n], radii r[n] > 0) as a new layer and
 * returns its number in *layer.  style may be NULL (defaults). */
int mm_scene_add_spheres(mm_scene *s, size_t n, const double *xyz,
                         const double *r, const mm_sphere_style *style,
                         int *layer, mm_err *err);

/* Void pseudo-spheres: a sphere layer in one colour (rgb NULL: the palette's
 * void colour) and opacity, not pickable by default. */
int mm_scene_add_voids(mm_scene *s, size_t n, const double *xyz,
                       const double *r, const unsigned char *rgb,
                       double opacity, int *layer, mm_err *err);

/* Sticks between pairs of spheres of a sphere layer: pairs[2*nb] are indices
 * into that layer, radius in the spheres' units, one colour (NULL: dark
 * grey).  Replaces earlier bonds of that layer; nb = 0 removes them. */
int mm_scene_set_bonds(mm_scene *s, int layer, size_t nb, const size_t *pairs,
                       double radius, const unsigned char *rgb, mm_err *err);

/* Moves the spheres of a layer (n must equal the layer's count) without
 * rebuilding anything; r may be NULL to keep the radii.  Bonds follow. */
int mm_scene_update_spheres(mm_scene *s, int layer, size_t n,
                            const double *xyz, const double *r, mm_err *err);

/* New per-sphere colours for a layer (3n bytes). */
int mm_scene_recolor(mm_scene *s, int layer, size_t n,
                     const unsigned char *rgb8, mm_err *err);

typedef struct mm_skeleton_style {
    unsigned char edge_rgb[3];   /* default dark grey */
    double edge_width;           /* pixels (default 2) */
    int tubes;                   /* 1: shade lines as tubes (default 1) */
    unsigned char face_rgb[3];   /* default steel blue */
    double face_opacity;         /* default 0.35; 0 hides the faces */
} mm_skeleton_style;

void mm_skeleton_style_default(mm_skeleton_style *st);

/* Adds a skeleton layer: np points xyz[3np], ne edges (edges[2ne], point
 * indices) and nt triangles (tris[3nt]).  Any count but np may be 0. */
int mm_scene_add_skeleton(mm_scene *s, size_t np, const double *xyz,
                          size_t ne, const size_t *edges, size_t nt,
                          const size_t *tris, const mm_skeleton_style *style,
                          int *layer, mm_err *err);

/* Replaces the geometry of a skeleton layer (same style), e.g. per frame. */
int mm_scene_set_skeleton(mm_scene *s, int layer, size_t np, const double *xyz,
                          size_t ne, const size_t *edges, size_t nt,
                          const size_t *tris, mm_err *err);

/* A triangle mesh layer (the cartoon of viz/cartoon.h): np points xyz[3np]
 * with unit normals[3np] (NULL: computed flat by VTK) and colours rgb8[3np],
 * nt triangles tris[3nt] of point indices; np and nt may be 0 (nothing
 * shows).  opacity in (0, 1]. */
int mm_scene_add_mesh(mm_scene *s, size_t np, const double *xyz, const double *normals,
                      const unsigned char *rgb8, size_t nt, const size_t *tris,
                      double opacity, int *layer, mm_err *err);

/* Replaces the geometry of a mesh layer (same opacity), e.g. per frame. */
int mm_scene_set_mesh(mm_scene *s, int layer, size_t np, const double *xyz,
                      const double *normals, const unsigned char *rgb8, size_t nt,
                      const size_t *tris, mm_err *err);

/* Text labels at points xyz[3n] (text[i], colour rgb8[3i..]), drawn facing
 * the camera and over what is behind them; replaces the earlier labels (n = 0
 * removes them).  Not layers: they are neither framed nor picked. */
int mm_scene_set_labels(mm_scene *s, size_t n, const double *xyz, const char *const *text,
                        const unsigned char *rgb8, mm_err *err);

/* One line of text in the top left corner of every render (a strip's frame
 * label); NULL or "" hides it. */
int mm_scene_set_caption(mm_scene *s, const char *text, mm_err *err);

/* Shows or hides a layer (hidden layers are not framed or picked). */
int mm_scene_show(mm_scene *s, int layer, int visible, mm_err *err);

/* Points the camera along `view` and fits bounds[6] (xmin xmax ymin ymax zmin
 * zmax), or, when bounds is NULL, every visible sphere and skeleton point.
 * A no-op while the camera is frozen. */
int mm_scene_frame(mm_scene *s, int view, const double *bounds, mm_err *err);

/* frozen = 1: later mm_scene_frame calls keep the current camera. */
void mm_scene_freeze_camera(mm_scene *s, int frozen);

typedef struct mm_camera {
    double position[3], focal[3], up[3];
    double view_angle;      /* degrees, perspective */
    double parallel_scale;  /* half the viewport height, orthographic */
    int parallel;
} mm_camera;

int mm_scene_get_camera(const mm_scene *s, mm_camera *cam, mm_err *err);

/* Renders and copies the image into rgba (width*height*4 bytes, top row
 * first). */
int mm_scene_render_rgba(mm_scene *s, unsigned char *rgba, mm_err *err);

/* The sphere under pixel (x, y) (from the top left) in the current view: the
 * nearest one of the visible, pickable layers.  MM_EEMPTY when there is none
 * (background or a non-pickable layer). */
int mm_scene_pick(mm_scene *s, int x, int y, int *layer, size_t *index,
                  mm_err *err);

/* The image size of the scene. */
void mm_scene_size(const mm_scene *s, int *width, int *height);

#ifdef __cplusplus
}
#endif

#endif
