/* molmorph/render_scene.c — frames of a source as scene layers; see
 * molmorph/render_scene.h. */
#include "molmorph/render_scene.h"

#include <jansson.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/align.h"
#include "core/alloc.h"
#include "core/alpha.h"
#include "core/elements.h"
#include "core/hierarchy.h"
#include "core/track.h"
#include "core/tunnels.h"
#include "formats/source.h"
#include "viz/cartoon.h"
#include "viz/cavsurf.h"
#include "viz/palette.h"

#define NO_PAIR ((size_t)-1)

static const unsigned char kUnmatched[3] = {200, 200, 200};
static const unsigned char kGhost[3] = {185, 185, 185};
static const unsigned char kLining[3] = {255, 185, 30};
static const double kGhostOpacity = 0.1, kBothOpacity = 0.2;
/* Lining atoms are opaque balls of half their radius, so the void sphere
 * they surround shows through the gaps between them. */
static const double kLiningScale = 0.5;
/* Skeleton vertices are drawn as balls of a quarter of the sphere radius:
 * big enough to carry the colour, small enough to leave the edges visible. */
static const double kVertexScale = 0.25;
/* Cartoon colours by secondary structure (with --color element): helices
 * red, strands yellow, coil pale green, as PyMOL's util.cbss. */
static const unsigned char kHelix[3] = {230, 60, 60}, kStrand[3] = {240, 200, 40},
                           kCoil[3] = {150, 200, 150};
/* Trace atoms farther apart than this start a new segment (a chain break):
 * Cα-Cα is 3.8 Å, P-P at most about 7.5 Å. */
/* --cavities: translucent surfaces over an opaque cartoon (or faint atoms). */
static const double kCavOpacity = 0.45, kCavAtomOpacity = 0.25;
static const double kCaGap = 4.3, kPGap = 8.0;

/* A sphere layer whose count may change from frame to frame (void lining,
 * voids, the atoms of a list of files): one scene layer per count seen,
 * only the current one visible. */
typedef struct pool {
    mm_sphere_style style;
    int *layer;
    size_t *count;
    size_t n;
    long active;        /* index into layer/count; -1 when nothing shows */
    size_t *map;        /* sphere i of the active layer is shown sphere map[i] */
} pool;

struct mm_cli_rscene {
    mm_cli_rscene_opts o;
    mm_cli_input_opts in;  /* in.policy.select is select below */
    mm_atomsel *select;    /* --select, compiled */
    char cmd[32];
    mm_source *src;
    size_t nframes;
    int have_frame;        /* the current frame: */
    size_t k;
    mm_frame fr;
    mm_selection *sel;
    mm_spheres *atoms;
    mm_spheres *level;     /* spheres of level lod when lod > 0 */
    int lod;
    mm_hierarchy *h;       /* built on, or refitted to, frame h_frame */
    size_t h_frame;
    size_t *pair_of;       /* sphere -> its first pair (with a report) */
    size_t n_pair_of;
    size_t *pair_of_b;     /* the same for side b, with --side-by-side */
    size_t n_pair_of_b;
    int have_xf;           /* --side-by-side: frame 0 (A) is moved by xf */
    mm_xform xf;
    mm_scene *scene;
    pool main, lining, voids, necks;
    int skel_layer;
    int cav_layer;         /* --cavities: the surfaces (one mesh layer) */
    int line_layer;        /* and the tunnels' centrelines (a skeleton) */
    int cartoon_layer;
    double *res_t;         /* per shown atom: position along its chain, 0..1 */
    size_t *res_run;       /* per shown atom: first atom of its residue */
    size_t n_pairs;        /* pairs of the report (rainbow of --color match) */
    int (*dom_range)[3];   /* --color domain: residues lo..hi are domain d */
    size_t n_dom_range;
    double *fit_xyz, *fit_r;  /* every sphere of the fitted frames */
    size_t n_fit;
    int framed, warned, pbc_noted;
};

void mm_cli_rscene_opts_default(mm_cli_rscene_opts *o)
{
    memset(o, 0, sizeof *o);
    o->color = MM_CLI_RCOLOR_ELEMENT;
    o->style = MM_CLI_RSTYLE_SPHERES;
    o->view = MM_VIEW_BEST;
    o->side = 'a';
    o->width = 800;
    o->height = 600;
}

static int word_index(const char *arg, const char *const *words)
{
    for (int i = 0; words[i]; i++)
        if (strcmp(arg, words[i]) == 0)
            return i;
    return -1;
}

static int parse_size(const char *arg, int *w, int *h)
{
    char *end;
    long a = strtol(arg, &end, 10), b;
    if (end == arg || (*end != 'x' && *end != 'X'))
        return -1;
    const char *p = end + 1;
    b = strtol(p, &end, 10);
    if (end == p || *end || a < 16 || b < 16 || a > 8192 || b > 8192)
        return -1;
    *w = (int)a;
    *h = (int)b;
    return 0;
}

int mm_cli_rscene_option(const char *cmd, int opt, const char *arg, mm_cli_rscene_opts *o)
{
    static const char *const colors[] = {"element", "chain", "match", "level", "void",
                                         "rainbow", "domain", NULL};
    static const char *const styles[] = {"spheres", "skeleton", "both", "cartoon", NULL};
    static const char *const views[] = {"x", "y", "z", "best", NULL};
    int v;
    switch (opt) {
    case 'c':
        if ((v = word_index(arg, colors)) < 0)
            return mm_cli_usage(cmd, "--color is element, chain, rainbow, match, domain, level or "
                                "void, not '%s'", arg), -1;
        o->color = v;
        return 0;
    case 's':
        if ((v = word_index(arg, styles)) < 0)
            return mm_cli_usage(cmd, "--style is spheres, skeleton, both or cartoon, not '%s'",
                                arg), -1;
        o->style = v;
        return 0;
    case 'v':
        if ((v = word_index(arg, views)) < 0)
            return mm_cli_usage(cmd, "--view is x, y, z or best, not '%s'", arg), -1;
        o->view = MM_VIEW_X + v;
        return 0;
    case 'S':
        if (parse_size(arg, &o->width, &o->height))
            return mm_cli_usage(cmd, "--size needs WxH, each 16 to 8192 pixels, not '%s'", arg), -1;
        return 0;
    case 'L':
        if (mm_cli_int(arg, 0, 1000, &o->lod))
            return mm_cli_usage(cmd, "--lod needs a hierarchy level from 0, not '%s'", arg), -1;
        return 0;
    case 'R':
        o->report = arg;
        return 0;
    case 'A':
        if (strcmp(arg, "a") && strcmp(arg, "b"))
            return mm_cli_usage(cmd, "--side is a or b, not '%s'", arg), -1;
        o->side = arg[0];
        return 0;
    default:
        return mm_cli_usage(cmd, "unknown option"), -1;
    }
}

int mm_cli_rscene_check(const char *cmd, const mm_cli_rscene_opts *o)
{
    if (o->report && o->color != MM_CLI_RCOLOR_MATCH && o->color != MM_CLI_RCOLOR_DOMAIN)
        return mm_cli_usage(cmd, "--report goes with --color match or domain"), -1;
    if (o->color == MM_CLI_RCOLOR_DOMAIN && !o->report)
        return mm_cli_usage(cmd, "--color domain needs --report R.json (a `morph --domains` "
                            "report)"), -1;
    if (o->side == 'b' && !o->report)
        return mm_cli_usage(cmd, "--side needs --report"), -1;
    if (o->cavities && (o->lod > 0 || o->need_levels || o->color == MM_CLI_RCOLOR_LEVEL ||
                        o->color == MM_CLI_RCOLOR_VOID || o->style == MM_CLI_RSTYLE_SKELETON ||
                        o->style == MM_CLI_RSTYLE_BOTH))
        return mm_cli_usage(cmd, "--cavities draws the cavities over a cartoon or the atoms: "
                            "not with --lod, --color level or void, or --style skeleton or "
                            "both"), -1;
    if (o->style == MM_CLI_RSTYLE_CARTOON && (o->lod > 0 || o->need_levels ||
                                              o->color == MM_CLI_RCOLOR_LEVEL ||
                                              o->color == MM_CLI_RCOLOR_VOID))
        return mm_cli_usage(cmd, "--style cartoon draws the atoms: not with --lod or "
                            "--color level or void"), -1;
    return 0;
}

size_t mm_cli_rscene_nframes(const mm_cli_rscene *r)
{
    return r->nframes;
}

const char *mm_cli_rscene_label(const mm_cli_rscene *r)
{
    return r->have_frame ? r->fr.label : "";
}

size_t mm_cli_rscene_current_frame(const mm_cli_rscene *r)
{
    return r->k;
}

int mm_cli_rscene_current_lod(const mm_cli_rscene *r)
{
    return r->lod;
}

mm_scene *mm_cli_rscene_scene(mm_cli_rscene *r)
{
    return r->scene;
}

/* ---------------------------------------------------------------- frames */

static void drop_frame(mm_cli_rscene *r)
{
    mm_spheres_free(r->level);
    mm_spheres_free(r->atoms);
    mm_selection_free(r->sel);
    free(r->res_t);
    free(r->res_run);
    r->res_t = NULL;
    r->res_run = NULL;
    if (r->have_frame)
        mm_frame_release(&r->fr);
    r->level = r->atoms = NULL;
    r->sel = NULL;
    r->have_frame = 0;
}

static int load_frame(mm_cli_rscene *r, size_t k, mm_err *err)
{
    if (r->have_frame && r->k == k)
        return MM_OK;
    drop_frame(r);
    char missing[256] = "";
    mm_policy p = r->in.policy;
    int rc = mm_source_frame(r->src, k, &r->fr, err);
    if (rc)
        return rc;
    r->have_frame = 1;
    r->k = k;
    r->lod = 0;
    if (!r->pbc_noted++)
        mm_cli_source_note(r->cmd, r->fr.label, r->src, &r->in);
    p.model = r->fr.model;
    p.input_select = r->fr.select;
    rc = mm_select(r->fr.mol, &p, &r->sel, err);
    if (!rc)
        rc = mm_select_spheres(r->fr.mol, r->sel, p.probe, &r->atoms, missing, sizeof missing,
                               err);
    if (rc) {
        drop_frame(r);
        return rc;
    }
    for (size_t i = 0; i < r->atoms->n && r->o.radii_bfactor; i++) {
        double bf = r->fr.mol->atoms[r->sel->atom[i]].bfactor;
        if (bf > 0 && bf <= MM_RADIUS_MAX)
            r->atoms->r[i] = bf;
    }
    if (r->have_xf && k == 0)
        mm_xform_apply_n(&r->xf, r->atoms->n, r->atoms->xyz, r->atoms->xyz);
    if (missing[0] && !r->in.quiet && !r->warned++)
        fprintf(stderr, "molmorph %s: warning: %s: no Bondi radius for %s; using %.2f Å\n",
                r->cmd, r->fr.label, missing, MM_DEFAULT_RADIUS);
    return MM_OK;
}

static int ensure_hierarchy(mm_cli_rscene *r, mm_err *err)
{
    if (r->h && r->h_frame == r->k)
        return MM_OK;
    if (r->h && mm_source_fixed_atoms(r->src) && r->h->count[0] == r->atoms->n) {
        int rc = mm_hierarchy_refit(r->h, r->atoms, err);
        if (!rc)
            r->h_frame = r->k;
        return rc;
    }
    mm_hierarchy_free(r->h);
    r->h = NULL;
    int rc = mm_hierarchy_build(r->atoms, &r->h, err);
    if (!rc)
        r->h_frame = r->k;
    return rc;
}

int mm_cli_rscene_nlevels(mm_cli_rscene *r, size_t *n, mm_err *err)
{
    int rc = ensure_hierarchy(r, err);
    if (!rc)
        *n = r->h->nlevels;
    return rc;
}

/* Makes the spheres of level lod (clamped) current; returns them. */
static const mm_spheres *shown_spheres(mm_cli_rscene *r, int lod, mm_err *err, int *rc)
{
    *rc = MM_OK;
    if (lod > 0 || r->o.color == MM_CLI_RCOLOR_LEVEL)
        *rc = ensure_hierarchy(r, err);
    if (*rc)
        return NULL;
    if (lod > 0 && (size_t)lod >= r->h->nlevels)
        lod = (int)r->h->nlevels - 1;
    if (lod != r->lod || (lod > 0 && !r->level)) {
        mm_spheres_free(r->level);
        r->level = NULL;
        if (lod > 0 && (*rc = mm_hierarchy_level_spheres(r->h, (size_t)lod, &r->level, err)))
            return NULL;
        r->lod = lod;
    }
    return lod > 0 ? r->level : r->atoms;
}

/* ---------------------------------------------------------------- colours */

/* Pair k's place in the rainbow of --color match: the pairs are sorted by
 * A's index, so the rainbow runs along A (and along B where the pairs keep
 * its order); without a report particle k of n is pair k. */
static double match_t(const mm_cli_rscene *r, size_t k)
{
    size_t n = r->pair_of ? r->n_pairs : r->atoms->n;
    return n > 1 ? (double)k / (double)(n - 1) : 0.0;
}

static int same_residue(const mm_atom *a, const mm_atom *b)
{
    return a->resseq == b->resseq && a->icode == b->icode && !strcmp(a->chain, b->chain) &&
           !strcmp(a->resname, b->resname);
}

/* Residues of the shown atoms (runs of one chain, number, insertion code and
 * name) and each atom's position along its chain (first residue 0, last 1):
 * the key of --color rainbow, the same in A, B and every frame of a morph. */
static int residue_positions(mm_cli_rscene *r, mm_err *err)
{
    size_t n = r->sel->n, first = 0, chain_first = 0, nres = 0;
    const mm_atom *at = r->fr.mol->atoms;
    if (r->res_t)
        return MM_OK;
    r->res_t = mm_alloc_array(n + 1, sizeof *r->res_t);
    r->res_run = mm_alloc_array(n + 1, sizeof *r->res_run);
    if (!r->res_t || !r->res_run)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i <= n; i++) {
        const mm_atom *a = i < n ? &at[r->sel->atom[i]] : NULL;
        int new_chain = !a || (i > 0 && strcmp(a->chain, at[r->sel->atom[i - 1]].chain));
        if (new_chain) {
            /* res_t holds residue ordinals until the chain's count is known */
            for (size_t j = chain_first; j < i; j++)
                r->res_t[j] = nres > 1 ? r->res_t[j] / (double)(nres - 1) : 0.0;
            chain_first = i;
            nres = 0;
        }
        if (!a)
            break;
        if (i == 0 || new_chain || !same_residue(a, &at[r->sel->atom[first]])) {
            first = i;
            nres++;
        }
        r->res_run[i] = first;
        r->res_t[i] = (double)(nres - 1);
    }
    return MM_OK;
}

static void atom_colour(const mm_cli_rscene *r, size_t i, unsigned char rgb[3])
{
    const mm_atom *a = &r->fr.mol->atoms[r->sel->atom[i]];
    size_t k = i;
    switch (r->o.color) {
    case MM_CLI_RCOLOR_CHAIN:
        mm_palette_chain(a->chain[0], rgb);
        break;
    case MM_CLI_RCOLOR_MATCH:
        if (r->pair_of_b && r->k == 1)
            k = i < r->n_pair_of_b ? r->pair_of_b[i] : NO_PAIR;
        else if (r->pair_of)
            k = i < r->n_pair_of ? r->pair_of[i] : NO_PAIR;
        if (k == NO_PAIR)
            memcpy(rgb, kUnmatched, 3);
        else
            mm_palette_rainbow(match_t(r, k), rgb);
        break;
    case MM_CLI_RCOLOR_RAINBOW:
        mm_palette_rainbow(r->res_t ? r->res_t[i] : 0.0, rgb);
        break;
    case MM_CLI_RCOLOR_DOMAIN:
        memcpy(rgb, kUnmatched, 3);
        for (size_t d = 0; d < r->n_dom_range; d++)
            if (a->resseq >= r->dom_range[d][0] && a->resseq <= r->dom_range[d][1])
                mm_palette_category((size_t)r->dom_range[d][2], rgb);
        break;
    case MM_CLI_RCOLOR_LEVEL:
        mm_palette_level(0, (int)r->h->nlevels, rgb);
        break;
    default:
        mm_palette_element(a->element, rgb);
    }
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

/* The most frequent colour among a node's atoms (ties: the smallest packed
 * value, so the choice does not depend on the order of the leaves). */
static void majority(const uint32_t *atom_rgb, const size_t *leaves, size_t n, uint32_t *tmp,
                     unsigned char rgb[3])
{
    for (size_t i = 0; i < n; i++)
        tmp[i] = atom_rgb[leaves[i]];
    qsort(tmp, n, sizeof *tmp, cmp_u32);
    uint32_t best = tmp[0];
    size_t best_run = 0;
    for (size_t i = 0, j; i < n; i = j) {
        for (j = i; j < n && tmp[j] == tmp[i]; j++)
            ;
        if (j - i > best_run) {
            best_run = j - i;
            best = tmp[i];
        }
    }
    rgb[0] = (unsigned char)(best >> 16);
    rgb[1] = (unsigned char)(best >> 8);
    rgb[2] = (unsigned char)best;
}

/* Colours of the shown spheres (3 bytes each), caller frees. */
static unsigned char *shown_colours(mm_cli_rscene *r, const mm_spheres *sp, mm_err *err)
{
    size_t na = r->atoms->n;
    unsigned char *rgb = mm_alloc_array(sp->n, 3), c[3];
    uint32_t *packed = r->lod > 0 ? mm_alloc_array(na, 2 * sizeof *packed) : NULL;
    if (!rgb || (r->lod > 0 && !packed)) {
        free(rgb);
        free(packed);
        return mm_err_set(err, MM_ENOMEM, "out of memory"), NULL;
    }
    if ((r->o.color == MM_CLI_RCOLOR_RAINBOW || r->o.style == MM_CLI_RSTYLE_CARTOON) &&
        residue_positions(r, err)) {
        free(rgb);
        free(packed);
        return NULL;
    }
    for (size_t i = 0; i < na && r->lod == 0; i++)
        atom_colour(r, i, rgb + 3 * i);
    for (size_t i = 0; i < na && r->lod > 0; i++) {
        atom_colour(r, i, c);
        packed[i] = (uint32_t)c[0] << 16 | (uint32_t)c[1] << 8 | c[2];
    }
    for (size_t i = 0; i < sp->n && r->lod > 0; i++) {
        const mm_hnode *n = &r->h->level[r->lod][i];
        if (r->o.color == MM_CLI_RCOLOR_LEVEL)
            mm_palette_level(r->lod, (int)r->h->nlevels, rgb + 3 * i);
        else
            majority(packed, r->h->leaves + n->leaf_first, n->leaf_count, packed + na,
                     rgb + 3 * i);
    }
    free(packed);
    return rgb;
}

/* ---------------------------------------------------------------- layers */

static void pool_init(pool *p, double opacity, int pickable)
{
    memset(p, 0, sizeof *p);
    mm_sphere_style_default(&p->style);
    p->style.opacity = opacity;
    p->style.pickable = pickable;
    p->active = -1;
}

static void pool_free(pool *p)
{
    free(p->layer);
    free(p->count);
    free(p->map);
}

static int pool_find_or_add(mm_scene *s, pool *p, size_t n, const double *xyz, const double *r,
                            const unsigned char *rgb, long *slot, mm_err *err)
{
    for (size_t i = 0; i < p->n; i++)
        if (p->count[i] == n) {
            *slot = (long)i;
            int rc = mm_scene_update_spheres(s, p->layer[i], n, xyz, r, err);
            return rc ? rc : mm_scene_recolor(s, p->layer[i], n, rgb, err);
        }
    int *nl = mm_realloc_array(p->layer, p->n + 1, sizeof *nl);
    if (nl)
        p->layer = nl;
    size_t *nc = nl ? mm_realloc_array(p->count, p->n + 1, sizeof *nc) : NULL;
    if (!nc)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    p->count = nc;
    mm_sphere_style st = p->style;
    st.rgb8 = rgb;
    int rc = mm_scene_add_spheres(s, n, xyz, r, &st, &p->layer[p->n], err);
    if (rc)
        return rc;
    p->count[p->n] = n;
    *slot = (long)p->n++;
    return MM_OK;
}

/* Shows n spheres in the pool (n = 0 hides it); adopts map (may be NULL:
 * sphere i is shown sphere i). */
static int pool_put(mm_scene *s, pool *p, size_t n, const double *xyz, const double *r,
                    const unsigned char *rgb, size_t *map, mm_err *err)
{
    long slot = -1;
    int rc = n ? pool_find_or_add(s, p, n, xyz, r, rgb, &slot, err) : MM_OK;
    if (!rc && p->active >= 0 && p->active != slot)
        rc = mm_scene_show(s, p->layer[p->active], 0, err);
    if (!rc && slot >= 0)
        rc = mm_scene_show(s, p->layer[slot], 1, err);
    free(p->map);
    p->map = map;
    if (!rc)
        p->active = slot;
    return rc;
}

/* Shown spheres idx[0..n-1] (idx NULL: all) into a pool, radii scaled. */
static int pool_put_subset(mm_scene *s, pool *p, const mm_spheres *sp, const unsigned char *rgb,
                           size_t *idx, size_t n, double scale, mm_err *err)
{
    double *xyz = mm_alloc_array(n, 3 * sizeof *xyz), *r = mm_alloc_array(n + 1, sizeof *r);
    unsigned char *c = mm_alloc_array(n, 3);
    int rc = xyz && r && c ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t i = 0; i < n && !rc; i++) {
        size_t j = idx ? idx[i] : i;
        memcpy(xyz + 3 * i, sp->xyz + 3 * j, 3 * sizeof *xyz);
        r[i] = sp->r[j] * scale;
        memcpy(c + 3 * i, rgb + 3 * j, 3);
    }
    if (!rc)
        rc = pool_put(s, p, n, xyz, r, c, idx, err);
    else
        free(idx);
    free(xyz);
    free(r);
    free(c);
    return rc;
}

static int show_skeleton(mm_cli_rscene *r, const mm_spheres *sp, mm_err *err)
{
    mm_alpha *a = NULL;
    mm_alpha_view v;
    int rc = mm_alpha_create(sp->n, sp->xyz, sp->r, &a, err);
    if (rc)
        return rc;
    mm_alpha_get_view(a, &v);
    if (r->skel_layer < 0) {
        mm_skeleton_style st;
        mm_skeleton_style_default(&st);
        rc = mm_scene_add_skeleton(r->scene, sp->n, sp->xyz, v.n_edges, v.edges, v.n_triangles,
                                   v.triangles, &st, &r->skel_layer, err);
    } else {
        rc = mm_scene_set_skeleton(r->scene, r->skel_layer, sp->n, sp->xyz, v.n_edges, v.edges,
                                   v.n_triangles, v.triangles, err);
    }
    mm_alpha_free(a);
    return rc;
}

/* Void mode: the voids' pseudo-spheres, and (atoms shown) the atoms split
 * into lining and the rest.  A void sphere has the void's volume, grown by
 * the probe radius: with a probe the void is where a probe's centre fits,
 * and the cavity is that region dilated by the probe. */
static int show_voids(mm_cli_rscene *r, const mm_spheres *sp, double scale, mm_err *err)
{
    mm_frame_topo *t = NULL;
    int rc = mm_track_analyze(r->atoms, NULL, &t, err);
    if (rc)
        return rc;
    size_t nv = t->n_voids, n = sp->n, nl = 0, ng = 0;
    double *vxyz = mm_alloc_array(nv, 3 * sizeof *vxyz), *vr = mm_alloc_array(nv + 1, sizeof *vr);
    unsigned char *vc = mm_alloc_array(nv, 3), *lin = mm_calloc_array(n + 1, 1), *grey = mm_alloc_array(n, 3);
    size_t *li = mm_alloc_array(n + 1, sizeof *li), *gi = mm_alloc_array(n + 1, sizeof *gi);
    if (!vxyz || !vr || !vc || !lin || !grey || !li || !gi)
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t v = 0; v < nv && !rc; v++) {
        const mm_void_summary *s = &t->voids[v];
        memcpy(vxyz + 3 * v, s->centre, sizeof s->centre);
        vr[v] = fmax(cbrt(3.0 * s->volume / (4.0 * M_PI)) + r->in.policy.probe, 0.3);
        mm_palette_void(vc + 3 * v);
        for (size_t j = 0; j < s->n_lining && r->lod == 0; j++)
            lin[s->lining[j]] = 1;
    }
    for (size_t i = 0; i < n && !rc; i++) {
        memcpy(grey + 3 * i, lin[i] ? kLining : kGhost, 3);
        if (lin[i])
            li[nl++] = i;
        else
            gi[ng++] = i;
    }
    if (!rc)
        rc = pool_put(r->scene, &r->voids, nv, vxyz, vr, vc, NULL, err);
    if (!rc)
        rc = pool_put_subset(r->scene, &r->lining, sp, grey, li, nl, scale * kLiningScale, err);
    else
        free(li);
    if (!rc)
        rc = pool_put_subset(r->scene, &r->main, sp, grey, gi, ng, scale, err);
    else
        free(gi);
    free(vxyz);
    free(vr);
    free(vc);
    free(lin);
    free(grey);
    mm_frame_topo_free(t);
    return rc;
}

/* ---------------------------------------------------------------- cavities */

/* The cavities' meshes, labels, centrelines and bottlenecks, gathered. */
typedef struct cavs {
    double *xyz, *nrm;
    unsigned char *rgb;
    size_t *tris;
    size_t np, nt, cap_p, cap_t;
    double lab_xyz[3 * 64];
    char lab_text[64][16];
    unsigned char lab_rgb[3 * 64];
    size_t nlab;
    double *line_xyz, *neck_xyz, *neck_r;
    size_t *edges;
    unsigned char *neck_rgb;
    size_t nline, nedge, nneck;
} cavs;

static void cavs_free(cavs *c)
{
    free(c->xyz);
    free(c->nrm);
    free(c->rgb);
    free(c->tris);
    free(c->line_xyz);
    free(c->edges);
    free(c->neck_xyz);
    free(c->neck_r);
    free(c->neck_rgb);
}

/* Appends mesh m in colour rgb. */
static int cavs_add_mesh(cavs *c, const mm_isosurf_mesh *m, const unsigned char rgb[3],
                         mm_err *err)
{
    if (c->np + m->np > c->cap_p) {
        size_t cap = 2 * (c->np + m->np);
        double *x = mm_realloc_array(c->xyz, cap, 3 * sizeof *x);
        c->xyz = x ? x : c->xyz;
        double *n = x ? mm_realloc_array(c->nrm, cap, 3 * sizeof *n) : NULL;
        c->nrm = n ? n : c->nrm;
        unsigned char *k = n ? mm_realloc_array(c->rgb, cap, 3) : NULL;
        c->rgb = k ? k : c->rgb;
        if (!k)
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        c->cap_p = cap;
    }
    if (c->nt + m->nt > c->cap_t) {
        size_t cap = 2 * (c->nt + m->nt);
        size_t *t = mm_realloc_array(c->tris, cap, 3 * sizeof *t);
        if (!t)
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        c->tris = t;
        c->cap_t = cap;
    }
    memcpy(c->xyz + 3 * c->np, m->xyz, m->np * 3 * sizeof *m->xyz);
    memcpy(c->nrm + 3 * c->np, m->normal, m->np * 3 * sizeof *m->normal);
    for (size_t i = 0; i < m->np; i++)
        memcpy(c->rgb + 3 * (c->np + i), rgb, 3);
    for (size_t i = 0; i < 3 * m->nt; i++)
        c->tris[3 * c->nt + i] = m->tris[i] + c->np;
    c->np += m->np;
    c->nt += m->nt;
    return MM_OK;
}

static void cavs_label(cavs *c, const char *kind, size_t id, const double *at,
                       const unsigned char rgb[3])
{
    if (c->nlab >= 64)
        return;
    snprintf(c->lab_text[c->nlab], sizeof c->lab_text[0], "%s%zu", kind, id + 1);
    memcpy(c->lab_xyz + 3 * c->nlab, at, 3 * sizeof *at);
    /* Darker than the surface, so the text reads on it and on white. */
    for (int k = 0; k < 3; k++)
        c->lab_rgb[3 * c->nlab + (size_t)k] = (unsigned char)(rgb[k] * 0.45);
    c->nlab++;
}

/* Cavity colours: voids and tunnels interleave the categorical palette, so
 * void k and tunnel k never share a colour and each keeps its own. */
static void cav_colour(int tunnel, size_t k, unsigned char rgb[3])
{
    mm_palette_category(2 * k + (size_t)tunnel, rgb);
}

static int add_voids(const mm_cli_rscene *r, const mm_spheres *cs, cavs *c, mm_err *err)
{
    mm_frame_topo *t = NULL;
    int rc = mm_track_analyze(cs, NULL, &t, err);
    for (size_t v = 0; !rc && v < t->n_voids; v++) {
        const mm_void_summary *s = &t->voids[v];
        mm_isosurf_mesh m = {0};
        unsigned char rgb[3];
        cav_colour(0, v, rgb);
        rc = mm_cavsurf_void(cs->n, cs->xyz, cs->r, s->n_tets, s->tets, s->centre, s->clearance,
                             r->o.cav_probe, MM_CAVSURF_SPACING, &m, err);
        if (!rc)
            rc = cavs_add_mesh(c, &m, rgb, err);
        cavs_label(c, "V", v, s->centre, rgb);
        mm_isosurf_mesh_free(&m);
    }
    mm_frame_topo_free(t);
    return rc;
}

/* A tunnel: its surface, its centreline (points and edges) and a ball at
 * its bottleneck of the bottleneck's radius. */
static int add_tunnel(cavs *c, const mm_tunnel *tu, size_t k, mm_err *err)
{
    mm_isosurf_mesh m = {0};
    unsigned char rgb[3];
    cav_colour(1, k, rgb);
    int rc = mm_cavsurf_tube(tu->n_path, tu->path_xyz, tu->path_radius, MM_CAVSURF_SPACING,
                             &m, err);
    if (!rc)
        rc = cavs_add_mesh(c, &m, rgb, err);
    mm_isosurf_mesh_free(&m);
    double *lx = rc ? NULL : mm_realloc_array(c->line_xyz, c->nline + tu->n_path, 3 * sizeof *lx);
    c->line_xyz = lx ? lx : c->line_xyz;
    size_t *e = lx ? mm_realloc_array(c->edges, c->nedge + tu->n_path, 2 * sizeof *e) : NULL;
    c->edges = e ? e : c->edges;
    double *nx = e ? mm_realloc_array(c->neck_xyz, c->nneck + 1, 3 * sizeof *nx) : NULL;
    c->neck_xyz = nx ? nx : c->neck_xyz;
    double *nr = nx ? mm_realloc_array(c->neck_r, c->nneck + 1, sizeof *nr) : NULL;
    c->neck_r = nr ? nr : c->neck_r;
    unsigned char *nc = nr ? mm_realloc_array(c->neck_rgb, c->nneck + 1, 3) : NULL;
    c->neck_rgb = nc ? nc : c->neck_rgb;
    if (!rc && !nc)
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    if (rc)
        return rc;
    for (size_t i = 0; i < tu->n_path; i++) {
        memcpy(c->line_xyz + 3 * (c->nline + i), tu->path_xyz + 3 * i, 3 * sizeof *lx);
        if (i + 1 < tu->n_path) {
            c->edges[2 * c->nedge] = c->nline + i;
            c->edges[2 * c->nedge++ + 1] = c->nline + i + 1;
        }
    }
    c->nline += tu->n_path;
    memcpy(c->neck_xyz + 3 * c->nneck, tu->bottleneck_xyz, sizeof tu->bottleneck_xyz);
    c->neck_r[c->nneck] = fmax(tu->bottleneck, 0.2);
    for (int q = 0; q < 3; q++)
        c->neck_rgb[3 * c->nneck + (size_t)q] = (unsigned char)(rgb[q] * 0.7);
    c->nneck++;
    cavs_label(c, "T", k, tu->bottleneck_xyz, rgb);
    return MM_OK;
}

static int add_tunnels(const mm_cli_rscene *r, const mm_spheres *cs, cavs *c, mm_err *err)
{
    mm_tunnels_opts o;
    mm_tunnels_opts_default(&o);
    o.probe = r->o.cav_probe;
    mm_tunnels *t = NULL;
    int rc = mm_tunnels_find_inflated(cs, &o, &t, err);
    for (size_t k = 0; !rc && k < t->n; k++)
        rc = add_tunnel(c, &t->t[k], k, err);
    mm_tunnels_free(t);
    return rc;
}

/* The gathered cavities into their layers (created on the first frame). */
static int put_cavities(mm_cli_rscene *r, const cavs *c, mm_err *err)
{
    int rc = r->cav_layer < 0
                 ? mm_scene_add_mesh(r->scene, c->np, c->xyz, c->nrm, c->rgb, c->nt, c->tris,
                                     kCavOpacity, &r->cav_layer, err)
                 : mm_scene_set_mesh(r->scene, r->cav_layer, c->np, c->xyz, c->nrm, c->rgb,
                                     c->nt, c->tris, err);
    if (!rc && c->nline && r->line_layer < 0) {
        mm_skeleton_style st;
        mm_skeleton_style_default(&st);
        st.face_opacity = 0;
        st.edge_width = 3;
        rc = mm_scene_add_skeleton(r->scene, c->nline, c->line_xyz, c->nedge, c->edges, 0, NULL,
                                   &st, &r->line_layer, err);
    } else if (!rc && c->nline) {
        rc = mm_scene_set_skeleton(r->scene, r->line_layer, c->nline, c->line_xyz, c->nedge,
                                   c->edges, 0, NULL, err);
    }
    if (!rc && r->line_layer >= 0)
        rc = mm_scene_show(r->scene, r->line_layer, c->nline > 0, err);
    if (!rc)
        rc = pool_put(r->scene, &r->necks, c->nneck, c->neck_xyz, c->neck_r, c->neck_rgb, NULL,
                      err);
    const char *text[64];
    for (size_t i = 0; i < c->nlab; i++)
        text[i] = c->lab_text[i];
    if (!rc)
        rc = mm_scene_set_labels(r->scene, c->nlab, c->lab_xyz, text, c->lab_rgb, err);
    return rc;
}

/* --cavities: every void and tunnel of the frame at the cavity probe, as
 * the surface of the space the probe sweeps (viz/cavsurf.h). */
static int show_cavities(mm_cli_rscene *r, mm_err *err)
{
    mm_spheres *cs = NULL;
    cavs c;
    memset(&c, 0, sizeof c);
    int rc = mm_spheres_create(r->atoms->n, &cs, err);
    double dp = r->o.cav_probe - r->in.policy.probe;
    for (size_t i = 0; !rc && i < cs->n; i++) {
        memcpy(cs->xyz + 3 * i, r->atoms->xyz + 3 * i, 3 * sizeof *cs->xyz);
        cs->r[i] = fmax(r->atoms->r[i] + dp, 0.01);
        cs->atom[i] = r->atoms->atom[i];
    }
    if (!rc)
        rc = add_voids(r, cs, &c, err);
    if (!rc)
        rc = add_tunnels(r, cs, &c, err);
    if (!rc)
        rc = put_cavities(r, &c, err);
    cavs_free(&c);
    mm_spheres_free(cs);
    return rc;
}

/* ---------------------------------------------------------------- cartoon */

static int is_water(const mm_atom *a)
{
    return !strcmp(a->resname, "HOH") || !strcmp(a->resname, "WAT") ||
           !strcmp(a->resname, "DOD") || !strcmp(a->resname, "SOL");
}

/* The trace residue of the residue starting at shown atom `first` (its Cα,
 * or P of a nucleotide, and its O), or 0 when it has none. */
static int trace_residue(const mm_cli_rscene *r, size_t first, size_t end,
                         mm_cartoon_residue *res)
{
    const mm_atom *at = r->fr.mol->atoms;
    int found = 0;
    memset(res, 0, sizeof *res);
    /* The shown spheres' centres, not the file's: --side-by-side moves A. */
    for (size_t i = first; i < end; i++) {
        const mm_atom *a = &at[r->sel->atom[i]];
        const double *x = r->atoms->xyz + 3 * i;
        if (!strcmp(a->name, "CA") && !strcmp(a->element, "C") && !found) {
            memcpy(res->ca, x, sizeof res->ca);
            found = 1;
        } else if (!strcmp(a->name, "P") && !found) {
            memcpy(res->ca, x, sizeof res->ca);
            res->nucleic = found = 1;
        } else if (!strcmp(a->name, "O") && !res->has_o) {
            memcpy(res->o, x, sizeof res->o);
            res->has_o = 1;
        }
    }
    return found;
}

/* The trace of the shown atoms and, in keep[], the atoms that are drawn as
 * spheres beside the ribbon: those of residues without a trace atom (ligands,
 * ions, other hetero groups), never water. */
static size_t cartoon_trace(const mm_cli_rscene *r, const unsigned char *rgb,
                            mm_cartoon_residue *res, size_t *keep, size_t *nkeep)
{
    size_t n = r->sel->n, nres = 0;
    const mm_atom *at = r->fr.mol->atoms;
    *nkeep = 0;
    for (size_t i = 0, end; i < n; i = end) {
        for (end = i + 1; end < n && r->res_run[end] == i; end++)
            ;
        mm_cartoon_residue *q = &res[nres];
        if (!trace_residue(r, i, end, q)) {
            for (size_t j = i; j < end; j++)
                if (!is_water(&at[r->sel->atom[j]]))
                    keep[(*nkeep)++] = j;
            continue;
        }
        const mm_cartoon_residue *p = nres ? &res[nres - 1] : NULL;
        double d2 = 0;
        for (int k = 0; p && k < 3; k++)
            d2 += (q->ca[k] - p->ca[k]) * (q->ca[k] - p->ca[k]);
        double gap = q->nucleic ? kPGap : kCaGap;
        q->breaks = !p || p->nucleic != q->nucleic || d2 > gap * gap ||
                    strcmp(at[r->sel->atom[i]].chain, at[r->sel->atom[r->res_run[i - 1]]].chain);
        memcpy(q->rgb, rgb + 3 * i, 3);
        for (size_t j = i; j < end; j++)
            if (!strcmp(at[r->sel->atom[j]].name, "CA") || !strcmp(at[r->sel->atom[j]].name, "P"))
                memcpy(q->rgb, rgb + 3 * j, 3);
        nres++;
    }
    return nres;
}

/* The ribbon as the cartoon mesh layer, and the hetero atoms as spheres. */
static int show_cartoon(mm_cli_rscene *r, const mm_spheres *sp, const unsigned char *rgb,
                        mm_err *err)
{
    size_t n = r->sel->n, nkeep = 0;
    mm_cartoon_residue *res = mm_alloc_array(n + 1, sizeof *res);
    size_t *keep = mm_alloc_array(n + 1, sizeof *keep);
    char *ss = mm_alloc_array(n + 1, 1);
    mm_cartoon_mesh m = {0};
    int rc = res && keep && ss ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
    size_t nres = rc ? 0 : cartoon_trace(r, rgb, res, keep, &nkeep);
    if (!rc)
        mm_cartoon_assign(nres, res, ss);
    for (size_t i = 0; i < nres && !rc && r->o.color == MM_CLI_RCOLOR_ELEMENT; i++)
        memcpy(res[i].rgb, ss[i] == MM_CARTOON_HELIX ? kHelix
                           : ss[i] == MM_CARTOON_STRAND ? kStrand : kCoil, 3);
    if (!rc)
        rc = mm_cartoon_build(nres, res, ss, NULL, &m, err);
    if (!rc && r->cartoon_layer < 0)
        rc = mm_scene_add_mesh(r->scene, m.np, m.xyz, m.normal, m.rgb, m.nt, m.tris, 1.0,
                               &r->cartoon_layer, err);
    else if (!rc)
        rc = mm_scene_set_mesh(r->scene, r->cartoon_layer, m.np, m.xyz, m.normal, m.rgb, m.nt,
                               m.tris, err);
    if (!rc && nkeep == 0)
        rc = pool_put(r->scene, &r->main, 0, NULL, NULL, NULL, NULL, err);
    else if (!rc) {
        rc = pool_put_subset(r->scene, &r->main, sp, rgb, keep, nkeep, 1.0, err);
        keep = NULL;
    }
    mm_cartoon_mesh_free(&m);
    free(res);
    free(keep);
    free(ss);
    return rc;
}

/* Frames the camera once: on the spheres of every fitted frame (a
 * temporary layer, hidden afterwards), else on what shows. */
static int frame_camera(mm_cli_rscene *r, mm_err *err)
{
    int rc = MM_OK, layer = -1;
    if (r->framed)
        return MM_OK;
    if (r->n_fit) {
        mm_sphere_style st;
        mm_sphere_style_default(&st);
        st.pickable = 0;
        rc = mm_scene_add_spheres(r->scene, r->n_fit, r->fit_xyz, r->fit_r, &st, &layer, err);
    }
    if (!rc)
        rc = mm_scene_frame(r->scene, r->o.view, NULL, err);
    if (!rc && layer >= 0)
        rc = mm_scene_show(r->scene, layer, 0, err);
    if (!rc) {
        mm_scene_freeze_camera(r->scene, 1);
        r->framed = 1;
    }
    free(r->fit_xyz);
    free(r->fit_r);
    r->fit_xyz = r->fit_r = NULL;
    r->n_fit = 0;
    return rc;
}

int mm_cli_rscene_show(mm_cli_rscene *r, size_t k, int lod, mm_err *err)
{
    int rc = k < r->nframes ? load_frame(r, k, err)
                            : mm_err_set(err, MM_EINVAL, "no frame %zu", k + 1);
    const mm_spheres *sp = rc ? NULL : shown_spheres(r, lod, err, &rc);
    unsigned char *rgb = rc ? NULL : shown_colours(r, sp, err);
    double scale = r->o.style == MM_CLI_RSTYLE_SKELETON ? kVertexScale : 1.0;
    if (!rc && !rgb)
        rc = err->code ? err->code : MM_ENOMEM;
    if (!rc && r->o.color == MM_CLI_RCOLOR_VOID)
        rc = show_voids(r, sp, scale, err);
    else if (!rc && r->o.style == MM_CLI_RSTYLE_CARTOON)
        rc = show_cartoon(r, sp, rgb, err);
    else if (!rc)
        rc = pool_put_subset(r->scene, &r->main, sp, rgb, NULL, sp->n, scale, err);
    if (!rc && (r->o.style == MM_CLI_RSTYLE_SKELETON || r->o.style == MM_CLI_RSTYLE_BOTH))
        rc = show_skeleton(r, sp, err);
    if (!rc && r->o.cavities)
        rc = show_cavities(r, err);
    if (!rc)
        rc = frame_camera(r, err);
    free(rgb);
    return rc;
}

/* ---------------------------------------------------------------- fit */

static int append_fit(mm_cli_rscene *r, const mm_spheres *sp, mm_err *err)
{
    size_t m = r->n_fit + sp->n;
    double *x = mm_realloc_array(r->fit_xyz, m, 3 * sizeof *x);
    if (x)
        r->fit_xyz = x;
    double *rr = x ? mm_realloc_array(r->fit_r, m, sizeof *rr) : NULL;
    if (!rr)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    r->fit_r = rr;
    memcpy(r->fit_xyz + 3 * r->n_fit, sp->xyz, 3 * sp->n * sizeof *x);
    memcpy(r->fit_r + r->n_fit, sp->r, sp->n * sizeof *rr);
    r->n_fit = m;
    return MM_OK;
}

/* The camera is fitted to at most this many spheres (64 MB of them): a longer
 * trajectory contributes every k-th frame and its last. */
#define MAX_FIT_SPHERES 4000000

int mm_cli_rscene_fit(mm_cli_rscene *r, const size_t *frames, size_t n, int lod, mm_err *err)
{
    int rc = MM_OK;
    size_t per = r->atoms ? r->atoms->n : 1, step = 1;
    while (n / step * per > MAX_FIT_SPHERES)
        step++;
    for (size_t f = 0; f < n && !rc; f = f + step < n || f == n - 1 ? f + step : n - 1) {
        const mm_spheres *sp = NULL;
        rc = load_frame(r, frames[f], err);
        if (!rc)
            sp = shown_spheres(r, lod, err, &rc);
        if (!rc)
            rc = append_fit(r, sp, err);
    }
    return rc;
}

/* ---------------------------------------------------------------- picking */

static void atom_words(const mm_atom *a, char *buf, size_t size)
{
    char icode[2] = {a->icode == ' ' ? '\0' : a->icode, '\0'};
    snprintf(buf, size, "chain %s residue %s %d%s atom %s serial %d",
             a->chain[0] ? a->chain : "-", a->resname, a->resseq, icode, a->name, a->serial);
}

int mm_cli_rscene_describe(const mm_cli_rscene *r, int layer, size_t index, char *buf, size_t size)
{
    const pool *pools[2] = {&r->main, &r->lining};
    char words[160];
    for (int p = 0; p < 2; p++) {
        const pool *pl = pools[p];
        if (pl->active < 0 || pl->layer[pl->active] != layer || !r->have_frame)
            continue;
        size_t i = pl->map ? pl->map[index] : index;
        if (r->lod == 0) {
            atom_words(&r->fr.mol->atoms[r->sel->atom[i]], words, sizeof words);
            snprintf(buf, size, "%s (sphere %zu, frame %zu)", words, i, r->k + 1);
        } else {
            const mm_hnode *n = &r->h->level[r->lod][i];
            size_t first = r->h->leaves[n->leaf_first];
            atom_words(&r->fr.mol->atoms[r->sel->atom[first]], words, sizeof words);
            snprintf(buf, size, "level %d sphere %zu: %zu atoms, radius %.2f Å, first %s "
                     "(frame %zu)", r->lod, i, n->leaf_count, n->r, words, r->k + 1);
        }
        return 0;
    }
    return -1;
}

/* ---------------------------------------------------------------- open */

/* Reads the report's pairs of side col (0 a, 1 b) into *pair_of. */
static int load_report_side(mm_cli_rscene *r, size_t col, size_t **pair_of, size_t *n_pair_of,
                            mm_err *err)
{
    json_error_t je;
    const char *path = r->o.report;
    json_t *j = json_load_file(path, 0, &je), *pairs = j ? json_object_get(j, "pairs") : NULL;
    size_t n = json_array_size(pairs), top = 0, i;
    int rc = MM_OK;
    if (!j)
        return mm_err_set(err, MM_EPARSE, "%s:%d: %s", path, je.line, je.text);
    if (!json_is_array(pairs) || n == 0)
        rc = mm_err_set(err, MM_EPARSE, "%s: no \"pairs\" (is it a `molmorph morph --report`?)",
                        path);
    for (i = 0; i < n && !rc; i++) {
        json_t *p = json_array_get(pairs, i), *v = json_array_get(p, col);
        if (json_array_size(p) != 2 || !json_is_integer(v) || json_integer_value(v) < 0)
            rc = mm_err_set(err, MM_EPARSE, "%s: pair %zu is not [a_index, b_index]", path, i + 1);
        else if ((size_t)json_integer_value(v) >= top)
            top = (size_t)json_integer_value(v) + 1;
    }
    if (!rc && !(*pair_of = mm_alloc_array(top, sizeof **pair_of)))
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    for (i = 0; i < top && !rc; i++)
        (*pair_of)[i] = NO_PAIR;
    for (i = 0; i < n && !rc; i++) {
        size_t s = (size_t)json_integer_value(json_array_get(json_array_get(pairs, i), col));
        if ((*pair_of)[s] == NO_PAIR)
            (*pair_of)[s] = i;
    }
    if (!rc) {
        *n_pair_of = top;
        r->n_pairs = n;
    }
    if (!rc && top > r->atoms->n)
        rc = mm_err_set(err, MM_EINVAL, "%s: the pairs name sphere %zu of side %c but %s has "
                        "%zu spheres (was the report made from this file, with these options?)",
                        path, top - 1, col ? 'b' : 'a', r->fr.label, r->atoms->n);
    json_decref(j);
    return rc;
}

/* Appends the ranges of one domain's "residues" ("1-29,75-117,160-214"). */
static int add_ranges(mm_cli_rscene *r, const char *text, int dom, const char *path, mm_err *err)
{
    const char *p = text;
    while (*p) {
        char *end;
        long lo = strtol(p, &end, 10), hi = lo;
        if (end == p)
            return mm_err_set(err, MM_EPARSE, "%s: domain %d: bad residues \"%s\"", path,
                              dom + 1, text);
        if (*end == '-') {
            p = end + 1;
            hi = strtol(p, &end, 10);
            if (end == p)
                return mm_err_set(err, MM_EPARSE, "%s: domain %d: bad residues \"%s\"", path,
                                  dom + 1, text);
        }
        int (*nr)[3] = mm_realloc_array(r->dom_range, r->n_dom_range + 1, sizeof *nr);
        if (!nr)
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        r->dom_range = nr;
        nr[r->n_dom_range][0] = (int)lo;
        nr[r->n_dom_range][1] = (int)hi;
        nr[r->n_dom_range++][2] = dom;
        p = *end == ',' ? end + 1 : end;
        if (*end && *end != ',')
            return mm_err_set(err, MM_EPARSE, "%s: domain %d: bad residues \"%s\"", path,
                              dom + 1, text);
    }
    return MM_OK;
}

/* --color domain: the residue ranges of a `morph --domains` report. */
static int load_domains(mm_cli_rscene *r, mm_err *err)
{
    json_error_t je;
    const char *path = r->o.report;
    json_t *j = json_load_file(path, 0, &je);
    json_t *doms = json_object_get(json_object_get(j, "domains"), "domains"), *d;
    size_t i;
    int rc = MM_OK;
    if (!j)
        return mm_err_set(err, MM_EPARSE, "%s:%d: %s", path, je.line, je.text);
    if (!json_is_array(doms) || json_array_size(doms) == 0)
        rc = mm_err_set(err, MM_EPARSE, "%s: no \"domains\" (was it made with `molmorph morph "
                        "--domains --report`?)", path);
    json_array_foreach(doms, i, d)
    {
        json_t *res = json_object_get(d, "residues");
        if (!rc && !json_is_string(res))
            rc = mm_err_set(err, MM_EPARSE, "%s: domain %zu has no \"residues\"", path, i + 1);
        if (!rc)
            rc = add_ranges(r, json_string_value(res), (int)i, path, err);
    }
    json_decref(j);
    return rc;
}

/* The report's pairs for the side shown (both sides for --side-by-side,
 * each checked against its own input). */
static int load_report(mm_cli_rscene *r, mm_err *err)
{
    if (r->o.color == MM_CLI_RCOLOR_DOMAIN)
        return load_domains(r, err);
    if (!r->o.side_by_side)
        return load_report_side(r, r->o.side == 'b', &r->pair_of, &r->n_pair_of, err);
    int rc = load_frame(r, 0, err);
    if (!rc)
        rc = load_report_side(r, 0, &r->pair_of, &r->n_pair_of, err);
    if (!rc)
        rc = load_frame(r, 1, err);
    if (!rc)
        rc = load_report_side(r, 1, &r->pair_of_b, &r->n_pair_of_b, err);
    return rc;
}

/* --side-by-side: the pairs of A (frame 0) and B (frame 1) to fit on: the
 * report's, else atoms with the same chain, residue number, insertion code
 * and name (searched from where the last one matched, so files in the same
 * order cost one pass). */
static size_t match_b(const mm_cli_rscene *r, const mm_atom *a, size_t i, size_t hint)
{
    size_t nb = r->atoms->n;
    if (r->pair_of) {
        size_t k = i < r->n_pair_of ? r->pair_of[i] : NO_PAIR;
        for (size_t j = 0; j < r->n_pair_of_b && j < nb && k != NO_PAIR; j++)
            if (r->pair_of_b[j] == k)
                return j;
        return NO_PAIR;
    }
    for (size_t t = 0; t < nb; t++) {
        size_t c = (hint + t) % nb;
        const mm_atom *b = &r->fr.mol->atoms[r->sel->atom[c]];
        if (same_residue(a, b) && !strcmp(a->name, b->name))
            return c;
    }
    return NO_PAIR;
}

static size_t fit_pairs(const mm_cli_rscene *r, const mm_spheres *a, const mm_atom *const *aa,
                        double *pa, double *pb)
{
    size_t n = 0, hint = 0;
    for (size_t i = 0; i < a->n; i++) {
        size_t j = match_b(r, aa[i], i, hint);
        if (j == NO_PAIR)
            continue;
        hint = j + 1;
        memcpy(pa + 3 * n, a->xyz + 3 * i, 3 * sizeof *pa);
        memcpy(pb + 3 * n, r->atoms->xyz + 3 * j, 3 * sizeof *pb);
        n++;
    }
    return n;
}

static int fit_side_by_side(mm_cli_rscene *r, mm_err *err)
{
    mm_spheres a = {0};
    const mm_atom **aa = NULL;
    double *pa = NULL, *pb = NULL;
    int rc = r->nframes == 2 ? load_frame(r, 0, err)
                             : mm_err_set(err, MM_EINVAL, "--side-by-side needs two inputs, A "
                                          "and B (got %zu frames)", r->nframes);
    if (!rc) {
        a.n = r->atoms->n;
        a.xyz = mm_alloc_array(a.n, 3 * sizeof *a.xyz);
        aa = mm_alloc_array(a.n, sizeof *aa);
        pa = mm_alloc_array(a.n, 3 * sizeof *pa);
        pb = mm_alloc_array(a.n, 3 * sizeof *pb);
        if (!a.xyz || !aa || !pa || !pb)
            rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    for (size_t i = 0; i < a.n && !rc; i++)
        aa[i] = &r->fr.mol->atoms[r->sel->atom[i]];
    if (!rc) {
        memcpy(a.xyz, r->atoms->xyz, 3 * a.n * sizeof *a.xyz);
        /* frame 1's atoms replace frame 0's mol, whose atoms aa points into:
         * keep frame 0 alive by copying the atom records first */
        mm_atom *copy = mm_alloc_array(a.n, sizeof *copy);
        for (size_t i = 0; copy && i < a.n; i++)
            copy[i] = *aa[i];
        for (size_t i = 0; copy && i < a.n; i++)
            aa[i] = &copy[i];
        rc = copy ? load_frame(r, 1, err) : mm_err_set(err, MM_ENOMEM, "out of memory");
        size_t n = rc ? 0 : fit_pairs(r, &a, aa, pa, pb);
        mm_align_result res;
        if (!rc && n < 3)
            rc = mm_err_set(err, MM_EINVAL, "--side-by-side: %zu atoms of A match B's (same "
                            "chain, residue and name); give --report R.json", n);
        if (!rc && !(rc = mm_align_fit(n, pa, pb, NULL, 0, &res, err))) {
            r->xf = res.xf;
            r->have_xf = 1;
            drop_frame(r);
        }
        free(copy);
    }
    free(a.xyz);
    free(aa);
    free(pa);
    free(pb);
    return rc;
}

static int open_scene(mm_cli_rscene *r, mm_err *err)
{
    mm_scene_opts so;
    mm_scene_opts_default(&so);
    so.width = r->o.width;
    so.height = r->o.height;
    so.offscreen = !r->o.interactive;
    so.lights = MM_LIGHTS_HEADLIGHT;
    so.margin = 0.08;
    so.antialias = r->o.antialias;
    /* One blended pass: the cavity surfaces are closed and translucent, the atoms
     * behind them faint, and 8 depth peels cost a third of the frame time. */
    so.depth_peeling = !r->o.cavities;
    pool_init(&r->main, r->o.color == MM_CLI_RCOLOR_VOID ? kGhostOpacity
                        : r->o.style == MM_CLI_RSTYLE_BOTH ? kBothOpacity
                        : r->o.cavities ? kCavAtomOpacity
                        : 1.0, 1);
    pool_init(&r->lining, 1.0, 1);
    pool_init(&r->voids, 1.0, 0);
    pool_init(&r->necks, 0.8, 0);
    r->skel_layer = -1;
    r->cav_layer = r->line_layer = -1;
    r->cartoon_layer = -1;
    return mm_scene_create(&so, &r->scene, err);
}

int mm_cli_rscene_open(const char *cmd, const char *const *paths, size_t npaths,
                   const mm_cli_input_opts *in, const mm_cli_rscene_opts *o, mm_cli_rscene **out)
{
    mm_err err;
    mm_err_clear(&err);
    mm_cli_rscene *r = calloc(1, sizeof *r);
    int rc = r ? MM_OK : mm_err_set(&err, MM_ENOMEM, "out of memory");
    if (!rc) {
        r->o = *o;
        r->in = *in;
        snprintf(r->cmd, sizeof r->cmd, "%s", cmd);
        if (mm_cli_select_compile(cmd, in->select, "", &r->select)) {
            free(r);
            return MM_CLI_EXIT_USAGE;
        }
        r->in.policy.select = r->select;
        rc = open_scene(r, &err);
    }
    if (!rc)
        rc = mm_cli_source_open(cmd, paths, npaths, in, &r->src, &err);
    if (!rc && !(r->nframes = mm_source_nframes(r->src)))
        rc = mm_err_set(&err, MM_EEMPTY, "%s: no frames", paths[0]);
    if (!rc && in->frame && (size_t)in->frame > r->nframes)
        rc = mm_err_set(&err, MM_EINVAL, "%s has %zu frame%s: no frame %d", paths[0],
                        r->nframes, r->nframes == 1 ? "" : "s", in->frame);
    if (!rc)
        rc = load_frame(r, in->frame ? (size_t)in->frame - 1 : 0, &err);
    if (!rc && o->report)
        rc = load_report(r, &err);
    if (!rc && o->side_by_side)
        rc = fit_side_by_side(r, &err);
    if (!rc && o->side_by_side)
        rc = load_frame(r, 0, &err);
    if (!rc && (o->lod > 0 || o->color == MM_CLI_RCOLOR_LEVEL || o->need_levels))
        rc = ensure_hierarchy(r, &err);
    /* The same refusal, wording and status as `hierarchy --level`. */
    if (!rc && o->lod > 0 && (size_t)o->lod >= r->h->nlevels)
        rc = mm_err_set(&err, MM_EINVAL, "no level %d (the hierarchy has %zu)", o->lod,
                        r->h->nlevels);
    if (rc) {
        mm_cli_rscene_free(r);
        return mm_cli_fail(cmd, &err);
    }
    *out = r;
    return MM_CLI_EXIT_OK;
}

void mm_cli_rscene_free(mm_cli_rscene *r)
{
    if (!r)
        return;
    drop_frame(r);
    mm_scene_free(r->scene);
    mm_hierarchy_free(r->h);
    mm_source_free(r->src);
    mm_atomsel_free(r->select);
    pool_free(&r->main);
    pool_free(&r->lining);
    pool_free(&r->voids);
    pool_free(&r->necks);
    free(r->fit_xyz);
    free(r->fit_r);
    free(r->pair_of);
    free(r->pair_of_b);
    free(r->dom_range);
    free(r);
}

int mm_cli_rscene_display_start(mm_xvfb *x, int width, int height, mm_err *err)
{
    mm_xvfb_opts o;
    mm_xvfb_opts_default(&o);
    o.width = width > o.width ? width : o.width;
    o.height = height > o.height ? height : o.height;
    memset(x, 0, sizeof *x);
    x->display = -1;
    return mm_xvfb_start(x, &o, err);
}

void mm_cli_rscene_progress(const char *label, size_t done, size_t total, int show)
{
    if (!show)
        return;
    int width = 40, fill = total ? (int)(width * done / total) : width;
    fprintf(stderr, "\r%s [%.*s%*s] %zu/%zu frames", label, fill,
            "########################################", width - fill, "", done, total);
    if (done == total)
        fputc('\n', stderr);
}
