#include "formats/source.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "core/alloc.h"
#include "formats/dcd.h"
#include "formats/gro.h"
#include "formats/lines.h"
#include "formats/read.h"
#include "formats/trr.h"
#include "formats/xtc.h"

enum { SRC_MODELS, SRC_DCD, SRC_XTC, SRC_TRR, SRC_LIST };

struct mm_source {
    int kind;
    mm_mol *mol;        /* the models, or the trajectory's topology */
    mm_dcd *dcd;
    mm_xtc *xtc;
    mm_trr *trr;
    size_t *trr_frames; /* the TRR frames that hold coordinates */
    mm_gro_frame *gro;  /* per model, for a .gro input */
    char **files;       /* SRC_LIST */
    int *ks;            /* each file's @K, 0 for none */
    mm_atomsel **sels;  /* each file's {SELECTION}, NULL for none */
    size_t nfiles;
    mm_atomsel *sel;    /* the single input's {SELECTION} (SRC_MODELS, SRC_DCD) */
    char *top;          /* for DCD entries of a list */
    char *format;
    char *name;         /* the first input path, for labels */
    const char *fmt;    /* the input's format name (static) */
    size_t nframes;     /* frames in the input */
    size_t first, step, count;  /* the range view: frames first + i * step, i < count */
    int no_unwrap;
    unsigned char *model_done;  /* SRC_MODELS: models already unwrapped in place */
    mm_pbc_stats pbc;
    int stretch_checked;
    char *stretched;
};

static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), k = strlen(ext);
    return n > k && strcasecmp(path + n - k, ext) == 0;
}

/* "dcd", "xtc" or "trr" when path is such a trajectory (by its content
 * when it is a regular file, else by its name), else NULL. */
static const char *trajectory_kind(const char *path)
{
    const char *name;
    mm_err err;
    if (mm_read_detect(path, NULL, &name, &err) != MM_OK)
        return NULL;
    return !strcmp(name, "dcd") || !strcmp(name, "xtc") || !strcmp(name, "trr") ? name : NULL;
}

int mm_source_is_dcd(const char *path)
{
    const char *k = trajectory_kind(path);
    return k && !strcmp(k, "dcd");
}

int mm_source_is_trajectory(const char *path)
{
    return trajectory_kind(path) != NULL;
}

const char *mm_source_trajectory_format(const mm_source *s)
{
    return s->kind == SRC_DCD ? "DCD" : s->kind == SRC_XTC ? "XTC"
         : s->kind == SRC_TRR ? "TRR" : NULL;
}

/* Where in arg a trailing {SELECTION} starts ('{', or the ':' before it),
 * or NULL; the selection language has no '/' and no braces. */
static const char *select_start(const char *arg)
{
    size_t n = strlen(arg);
    if (!n || arg[n - 1] != '}')
        return NULL;
    const char *slash = strrchr(arg, '/');
    const char *open = strchr(slash ? slash : arg, '{');
    if (!open)
        return NULL;
    return open > arg && open[-1] == ':' ? open - 1 : open;
}

/* A trailing @K of arg[0..*n-1]: *k and *n shortened, or nothing. */
static int model_suffix(const char *arg, size_t *n, int *k, mm_err *err)
{
    size_t at = *n;
    while (at > 0 && arg[at - 1] >= '0' && arg[at - 1] <= '9')
        at--;
    if (at == *n || at == 0 || arg[at - 1] != '@')
        return MM_OK;
    long v = 0;
    for (size_t i = at; i < *n && v <= 100000000; i++)
        v = 10 * v + (arg[i] - '0');
    if (v < 1 || v > 100000000)
        return mm_err_set(err, MM_EINVAL, "%s: @K needs a model or frame number from 1", arg);
    *k = (int)v;
    *n = at - 1;
    return MM_OK;
}

static char *copy_part(const char *s, size_t n)
{
    char *c = mm_alloc_array(n + 1, 1);
    if (c) {
        memcpy(c, s, n);
        c[n] = '\0';
    }
    return c;
}

void mm_source_input_clear(mm_source_input *in)
{
    if (!in)
        return;
    free(in->path);
    free(in->select);
    memset(in, 0, sizeof *in);
}

int mm_source_input_parse(const char *arg, mm_source_input *out, mm_err *err)
{
    memset(out, 0, sizeof *out);
    size_t n = strlen(arg);
    int literal = !strcmp(arg, "-") || access(arg, F_OK) == 0;
    const char *sel = literal ? NULL : select_start(arg);
    if (sel) {
        const char *open = *sel == ':' ? sel + 1 : sel;
        size_t len = n - (size_t)(open - arg) - 2;
        if (strspn(open + 1, " \t") >= len)
            return mm_err_set(err, MM_EINVAL, "%s: empty {SELECTION} (use {all} for every atom)",
                              arg);
        if (!(out->select = copy_part(open + 1, len)))
            return mm_err_set(err, MM_ENOMEM, "out of memory");
        n = (size_t)(sel - arg);
        while (n > 0 && (arg[n - 1] == ' ' || arg[n - 1] == '\t'))
            n--;
    }
    int rc = literal ? MM_OK : model_suffix(arg, &n, &out->k, err);
    if (!rc && !(out->path = copy_part(arg, n)))
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    if (rc)
        mm_source_input_clear(out);
    return rc;
}

static int compile_input(const char *where, const char *text, mm_atomsel **out, mm_err *err)
{
    *out = NULL;
    if (!text)
        return MM_OK;
    int rc = mm_atomsel_compile(text, out, err);
    if (rc == MM_EPARSE) {
        char msg[MM_ERR_MSG];
        snprintf(msg, sizeof msg, "%s", err->msg);
        return mm_err_set(err, MM_EPARSE, "%s: {SELECTION}: %s", where, msg);
    }
    return rc;
}

/* Appends the input arg (relative to dir) to the list; where names it in
 * messages. */
static int add_file(mm_source *s, const char *dir, const char *arg, const char *where,
                    mm_err *err)
{
    size_t n = strlen(dir) + strlen(arg) + 2, i = s->nfiles;
    char **nf = mm_realloc_array(s->files, i + 1, sizeof *nf);
    if (nf)
        s->files = nf;
    int *nk = nf ? mm_realloc_array(s->ks, i + 1, sizeof *nk) : NULL;
    if (nk)
        s->ks = nk;
    mm_atomsel **ns = nk ? mm_realloc_array(s->sels, i + 1, sizeof *ns) : NULL;
    if (ns)
        s->sels = ns;
    char *joined = ns ? mm_alloc_array(n, 1) : NULL;
    if (!joined)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    snprintf(joined, n, "%s%s%s", dir, *dir ? "/" : "", arg);
    mm_source_input in;
    int rc = mm_source_input_parse(joined, &in, err);
    free(joined);
    if (!rc)
        rc = compile_input(where, in.select, &s->sels[i], err);
    if (rc) {
        mm_source_input_clear(&in);
        return rc;
    }
    s->files[i] = in.path;
    s->ks[i] = in.k;
    free(in.select);
    s->nfiles++;
    return MM_OK;
}

/* A list file: one path per line, relative to the list's folder; blank
 * lines and lines starting with '#' are skipped. */
static int read_list(mm_source *s, const char *path, mm_err *err)
{
    mm_lines *r;
    const char *line;
    size_t len;
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash)
        *slash = '\0';
    else
        dir[0] = '\0';
    int rc = mm_lines_open(path, &r, err);
    if (rc)
        return rc;
    while ((rc = mm_lines_next(r, &line, &len, err)) == MM_OK) {
        while (*line == ' ' || *line == '\t')
            line++;
        if (!*line || *line == '#')
            continue;
        char name[4096];
        snprintf(name, sizeof name, "%s", line);
        for (size_t k = strlen(name); k && (name[k - 1] == ' ' || name[k - 1] == '\t');)
            name[--k] = '\0';
        char where[4200];
        snprintf(where, sizeof where, "%s:%zu", path, mm_lines_number(r));
        if ((rc = add_file(s, name[0] == '/' ? "" : dir, name, where, err)))
            break;
    }
    mm_lines_close(r);
    if (rc == MM_EEMPTY && s->nfiles == 0)
        return mm_err_set(err, MM_EEMPTY, "%s: the list names no files", path);
    return rc == MM_EEMPTY ? MM_OK : rc;
}

/* The TRR frames with coordinates, in order. */
static int index_trr(mm_source *s, mm_err *err)
{
    size_t n = mm_trr_nframes(s->trr);
    if (!(s->trr_frames = mm_alloc_array(n ? n : 1, sizeof *s->trr_frames)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    for (size_t k = 0; k < n; k++)
        if (mm_trr_frame_flags(s->trr, k) & MM_TRR_X)
            s->trr_frames[s->nframes++] = k;
    return MM_OK;
}

static int open_reader(mm_source *s, const char *path, const char *kind, size_t *natoms,
                       mm_err *err)
{
    int rc;
    s->fmt = kind;
    if (!strcmp(kind, "xtc")) {
        s->kind = SRC_XTC;
        if ((rc = mm_xtc_open(path, &s->xtc, err)))
            return rc;
        *natoms = mm_xtc_natoms(s->xtc);
        s->nframes = mm_xtc_nframes(s->xtc);
    } else if (!strcmp(kind, "trr")) {
        s->kind = SRC_TRR;
        if ((rc = mm_trr_open(path, &s->trr, err)) || (rc = index_trr(s, err)))
            return rc;
        *natoms = mm_trr_natoms(s->trr);
    } else {
        s->kind = SRC_DCD;
        if ((rc = mm_dcd_open(path, &s->dcd, err)))
            return rc;
        *natoms = mm_dcd_natoms(s->dcd);
        s->nframes = mm_dcd_nframes(s->dcd);
    }
    return MM_OK;
}

static int open_trajectory(mm_source *s, const char *path, const char *top, mm_err *err)
{
    size_t natoms = 0;
    const char *kind = trajectory_kind(path);
    if (!top)
        return mm_err_set(err, MM_EINVAL, "%s: %s trajectory needs its topology (--top "
                          "FILE.pdb)", path, !strcmp(kind, "xtc") ? "an XTC"
                          : !strcmp(kind, "trr") ? "a TRR" : "a DCD");
    int rc = mm_read_topology(top, NULL, &s->mol, err);
    if (!rc)
        rc = open_reader(s, path, kind, &natoms, err);
    if (rc)
        return rc;
    if (natoms != s->mol->models[0].count)
        return mm_err_set(err, MM_EINVAL, "%s: %zu atoms per frame, but the topology %s has %zu",
                          path, natoms, top, s->mol->models[0].count);
    return MM_OK;
}

/* One structure file whose models are the frames; a .gro keeps what each
 * frame's title and box say. */
static int open_models(mm_source *s, const char *path, const char *format, mm_err *err)
{
    const char *fmt;
    int rc = mm_read_detect(path, format, &fmt, err);
    s->kind = SRC_MODELS;
    if (!rc && !strcmp(fmt, "gro")) {
        mm_lines *r;
        if ((rc = mm_lines_open(path, &r, err)) == MM_OK)
            rc = mm_gro_read_lines(r, &s->mol, &s->gro, err);
        mm_lines_close(r);
    } else if (!rc) {
        rc = mm_read(path, format, &s->mol, err);
    }
    if (!rc) {
        s->fmt = s->mol->format;
        s->nframes = s->mol->nmodels;
    }
    return rc;
}

/* One input as a source of its own frames: a DCD with top, a list file,
 * or a multi-model/multi-frame file. */
static int open_single(mm_source *s, const char *path, const char *top, const char *format,
                       mm_err *err)
{
    int rc;
    if (mm_source_is_trajectory(path))
        return open_trajectory(s, path, top, err);
    if (has_ext(path, ".txt") || has_ext(path, ".list")) {
        s->kind = SRC_LIST;
        rc = read_list(s, path, err);
        s->nframes = s->nfiles;
        return rc;
    }
    return open_models(s, path, format, err);
}

static int open_inputs(mm_source *s, const char *const *paths, size_t npaths, const char *top,
                       mm_err *err)
{
    mm_source_input in;
    int rc = npaths == 1 ? mm_source_input_parse(paths[0], &in, err) : MM_OK;
    if (!rc && npaths == 1 && !in.k) {
        rc = compile_input(paths[0], in.select, &s->sel, err);
        if (!rc)
            rc = open_single(s, in.path, top, s->format, err);
        mm_source_input_clear(&in);
        return rc;
    }
    if (npaths == 1)
        mm_source_input_clear(&in);
    s->kind = SRC_LIST;
    for (size_t i = 0; i < npaths && !rc; i++)
        rc = add_file(s, "", paths[i], paths[i], err);
    s->nframes = s->nfiles;
    return rc;
}

int mm_source_open(const char *const *paths, size_t npaths, const char *top,
                   const char *format, mm_source **out, mm_err *err)
{
    int rc = MM_OK;
    mm_source *s = calloc(1, sizeof *s);
    if (!s || (format && !(s->format = strdup(format))) || (npaths && !(s->name = strdup(paths[0])))
        || (top && !(s->top = strdup(top)))) {
        mm_source_free(s);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    rc = npaths ? open_inputs(s, paths, npaths, top, err) : mm_err_set(err, MM_EINVAL, "no input");
    if (!rc && s->kind == SRC_LIST)
        s->fmt = "list";
    s->first = 0;
    s->step = 1;
    s->count = s->nframes;
    if (rc) {
        mm_source_free(s);
        return rc;
    }
    *out = s;
    return MM_OK;
}

size_t mm_source_nframes(const mm_source *s)
{
    return s->count;
}

int mm_source_set_range(mm_source *s, long start, long stop, long step, mm_err *err)
{
    size_t n = s->nframes;
    if (start < 1 || step < 1 || stop < 0)
        return mm_err_set(err, MM_EINVAL, "frame ranges count from 1 with a step from 1");
    if ((size_t)start > n)
        return mm_err_set(err, MM_EINVAL, "no frame %ld: the input has %zu frames", start, n);
    size_t last = stop == 0 || (size_t)stop > n ? n : (size_t)stop;
    if (last < (size_t)start)
        return mm_err_set(err, MM_EINVAL, "the last frame (%zu) comes before the first (%ld)", last,
                          start);
    s->first = (size_t)start - 1;
    s->step = (size_t)step;
    s->count = (last - s->first - 1) / s->step + 1;
    return MM_OK;
}

size_t mm_source_input_frame(const mm_source *s, size_t k)
{
    return s->first + k * s->step;
}

const char *mm_source_warning(const mm_source *s)
{
    return s->dcd ? mm_dcd_warning(s->dcd) : s->xtc ? mm_xtc_warning(s->xtc)
         : s->trr ? mm_trr_warning(s->trr) : NULL;
}

int mm_source_fixed_atoms(const mm_source *s)
{
    return s->kind != SRC_LIST;
}

/* Reads trajectory frame k's coordinates and what the format tells of it:
 * the box, and the step and time (a DCD's from its header's timing). */
static int read_coords(mm_source *s, size_t k, double *xyz, mm_frame *f, mm_err *err)
{
    mm_traj_meta meta;
    long istart, nsavc;
    double dt;
    int rc;
    if (s->kind == SRC_DCD) {
        if ((rc = mm_dcd_read_frame(s->dcd, k, xyz, f->cell, err)))
            return rc;
        /* NAMD writes a zero cell record when it ran without a box. */
        f->has_cell = mm_dcd_has_cell(s->dcd)
                   && (f->cell[0] > 0 || f->cell[1] > 0 || f->cell[2] > 0);
        if (mm_dcd_timing(s->dcd, &istart, &nsavc, &dt)) {
            f->step = istart + (long)k * nsavc;
            f->time_ps = (double)f->step * dt;
            f->has_time = 1;
        }
        return MM_OK;
    }
    rc = s->kind == SRC_XTC ? mm_xtc_read_frame(s->xtc, k, xyz, &meta, err)
                            : mm_trr_read_frame(s->trr, s->trr_frames[k], xyz, NULL, NULL, &meta,
                                                err);
    if (rc)
        return rc;
    memcpy(f->cell, meta.cell, sizeof f->cell);
    f->has_cell = meta.has_cell;
    f->time_ps = meta.time_ps;
    f->has_time = 1;
    f->step = meta.step;
    return MM_OK;
}

static int trajectory_frame(mm_source *s, size_t k, mm_frame *f, mm_err *err)
{
    mm_mol *m;
    int rc = mm_mol_copy_model(s->mol, 1, &m, err);
    if (rc)
        return rc;
    double *xyz = mm_alloc_array(m->natoms, 3 * sizeof *xyz);
    if (!xyz) {
        mm_mol_free(m);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    if ((rc = read_coords(s, k, xyz, f, err)) == MM_OK)
        for (size_t i = 0; i < m->natoms; i++)
            memcpy(m->atoms[i].xyz, xyz + 3 * i, 3 * sizeof *xyz);
    free(xyz);
    if (rc) {
        mm_mol_free(m);
        return rc;
    }
    /* The molecule of an XTC or TRR frame carries the frame's box; a DCD
     * frame's molecule keeps its topology's CRYST1 (its cell is in f->cell). */
    if (f->has_cell && s->kind != SRC_DCD) {
        memcpy(m->cell, f->cell, sizeof m->cell);
        m->has_cell = 1;
    }
    f->mol = f->owned = m;
    f->model = 1;
    return MM_OK;
}

/* Model k of a multi-model file, with its .gro box and time or the
 * molecule's cell. */
static void models_frame(const mm_source *s, size_t k, mm_frame *f)
{
    f->mol = s->mol;
    f->model = (int)k + 1;
    if (s->gro) {
        memcpy(f->cell, s->gro[k].cell, sizeof f->cell);
        f->has_cell = s->gro[k].has_cell;
        f->time_ps = s->gro[k].time_ps;
        f->has_time = s->gro[k].has_time;
        f->step = s->gro[k].step;
    } else if (s->mol->has_cell) {
        memcpy(f->cell, s->mol->cell, sizeof f->cell);
        f->has_cell = 1;
    }
}

/* Entry k of a list: the file itself (model 1), or with @K (or for a
 * DCD) frame K of it, read through a source of its own. */
static int list_frame(mm_source *s, size_t k, mm_frame *f, mm_err *err)
{
    const char *path = s->files[k];
    int rc;
    mm_mol *m = NULL;
    if (has_ext(path, ".txt") || has_ext(path, ".list"))
        return mm_err_set(err, MM_EINVAL, "%s: a list cannot name a list", path);
    if (!s->ks[k] && !mm_source_is_trajectory(path)) {
        rc = mm_read(path, s->format, &m, err);
    } else {
        mm_source *one = calloc(1, sizeof *one);
        mm_frame sub;
        rc = one && (!s->format || (one->format = strdup(s->format)))
            && (one->name = strdup(path)) ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
        if (!rc)
            rc = open_single(one, path, s->top, s->format, err);
        if (!rc) {
            one->first = 0;
            one->step = 1;
            one->count = one->nframes;
        }
        if (!rc && (rc = mm_source_frame(one, (size_t)(s->ks[k] ? s->ks[k] - 1 : 0), &sub, err))
                       == MM_OK) {
            if (sub.owned)
                m = sub.owned, sub.owned = NULL;
            else
                rc = mm_mol_copy_model(sub.mol, sub.model, &m, err);
            mm_frame_release(&sub);
        }
        mm_source_free(one);
    }
    if (rc)
        return rc;
    f->mol = f->owned = m;
    f->model = 1;
    f->select = s->sels[k];
    f->has_cell = m->has_cell;
    memcpy(f->cell, m->cell, sizeof f->cell);
    if (s->ks[k])
        snprintf(f->label, sizeof f->label, "%s@%d", path, s->ks[k]);
    else
        snprintf(f->label, sizeof f->label, "%s", path);
    return MM_OK;
}

void mm_source_set_unwrap(mm_source *s, int on)
{
    s->no_unwrap = !on;
}

void mm_source_pbc_stats(const mm_source *s, mm_pbc_stats *st)
{
    *st = s->pbc;
}

void mm_source_pbc_add(mm_source *s, const mm_pbc_stats *st)
{
    s->pbc.molecules += st->molecules;
    s->pbc.atoms += st->atoms;
    s->pbc.frames += st->frames;
}

const char *mm_source_stretched(const mm_source *s)
{
    return s->stretched;
}

/* Without a box, the first frame's stretched bonds become the warning. */
static int check_stretched(mm_source *s, const mm_frame *f, mm_err *err)
{
    char msg[800];
    s->stretch_checked = 1;
    if (!mm_pbc_stretched_warning(f->mol, f->model, msg, sizeof msg))
        return MM_OK;
    if (!(s->stretched = strdup(msg)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    return MM_OK;
}

/* Makes the frame's molecules whole in its box; a frame lent from the
 * source's own models is unwrapped in place, once. */
static int unwrap_frame(mm_source *s, mm_frame *f, mm_err *err)
{
    if (!f->has_cell && f->mol->has_cell) {
        memcpy(f->cell, f->mol->cell, sizeof f->cell);
        f->has_cell = 1;
    }
    mm_pbc_box box;
    if (!f->has_cell || !mm_pbc_box_from_cell(f->cell, &box))
        return s->stretch_checked ? MM_OK : check_stretched(s, f, err);
    if (s->no_unwrap)
        return MM_OK;
    if (f->owned)
        return mm_pbc_unwrap_model(f->owned, f->model, f->cell, &s->pbc, err);
    if (f->mol != s->mol)
        return MM_OK;
    if (!s->model_done && !(s->model_done = calloc(s->mol->nmodels, 1)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    if (s->model_done[f->model - 1])
        return MM_OK;
    s->model_done[f->model - 1] = 1;
    return mm_pbc_unwrap_model(s->mol, f->model, f->cell, &s->pbc, err);
}

int mm_source_frame(mm_source *s, size_t k, mm_frame *f, mm_err *err)
{
    int rc = MM_OK;
    memset(f, 0, sizeof *f);
    f->step = -1;
    if (k >= s->count)
        return mm_err_set(err, MM_EINVAL, "no frame %zu (the input has %zu)", k + 1, s->count);
    k = s->first + k * s->step;
    if (s->kind == SRC_MODELS) {
        models_frame(s, k, f);
        snprintf(f->label, sizeof f->label, "%s#%zu", s->mol->source, k + 1);
    } else if (s->kind != SRC_LIST) {
        rc = trajectory_frame(s, k, f, err);
        snprintf(f->label, sizeof f->label, "%s#%zu", s->name, k + 1);
    } else {
        rc = list_frame(s, k, f, err);
    }
    if (s->kind != SRC_LIST)
        f->select = s->sel;
    if (!rc && (rc = unwrap_frame(s, f, err)))
        mm_frame_release(f);
    return rc;
}

/* The DCD's facts (the first frame is read for its box). */
static void dcd_summary(mm_dcd *d, mm_source_summary *out)
{
    long istart, nsavc;
    double dt;
    mm_err err;
    out->format = "dcd";
    out->frames = mm_dcd_nframes(d);
    out->atoms = mm_dcd_natoms(d);
    out->has_cell = mm_dcd_has_cell(d);
    if (mm_dcd_timing(d, &istart, &nsavc, &dt)) {
        out->has_time = 1;
        out->dt_ps = dt * (double)nsavc;
        out->first_step = istart;
        out->step_interval = nsavc;
        out->first_time_ps = (double)istart * dt;
    }
    double *xyz = out->has_cell && out->frames ? mm_alloc_array(out->atoms, 3 * sizeof *xyz)
                                               : NULL;
    if (!xyz || mm_dcd_read_frame(d, 0, xyz, out->cell, &err) != MM_OK
        || !(out->cell[0] > 0 || out->cell[1] > 0 || out->cell[2] > 0))
        out->has_cell = 0;
    free(xyz);
}

/* An XTC's or TRR's facts, from its first two frames' headers and box. */
static void gmx_summary(mm_source *s, size_t natoms, mm_source_summary *out)
{
    mm_frame f0, f1;
    mm_err err;
    double *xyz = mm_alloc_array(natoms ? natoms : 1, 3 * sizeof *xyz);
    out->format = s->fmt;
    out->frames = s->nframes;
    out->atoms = natoms;
    memset(&f0, 0, sizeof f0);
    memset(&f1, 0, sizeof f1);
    if (xyz && s->nframes && read_coords(s, 0, xyz, &f0, &err) == MM_OK) {
        memcpy(out->cell, f0.cell, sizeof out->cell);
        out->has_cell = f0.has_cell;
        out->has_time = 1;
        out->first_time_ps = f0.time_ps;
        out->first_step = f0.step;
        if (s->nframes > 1 && read_coords(s, 1, xyz, &f1, &err) == MM_OK) {
            out->dt_ps = f1.time_ps - f0.time_ps;
            out->step_interval = f1.step - f0.step;
        }
    }
    free(xyz);
}

int mm_source_info(const mm_source *s, mm_source_summary *out)
{
    mm_frame f;
    memset(out, 0, sizeof *out);
    out->format = s->fmt ? s->fmt : "";
    out->frames = s->nframes;
    out->first_step = -1;
    if (s->kind == SRC_LIST)
        return MM_OK;
    if (s->kind == SRC_DCD) {
        dcd_summary(s->dcd, out);
        return MM_OK;
    }
    if (s->kind == SRC_XTC || s->kind == SRC_TRR) {
        gmx_summary((mm_source *)s, s->mol->models[0].count, out);
        return MM_OK;
    }
    out->atoms = s->mol->models[0].count;
    memset(&f, 0, sizeof f);
    f.step = -1;
    models_frame(s, 0, &f);
    memcpy(out->cell, f.cell, sizeof out->cell);
    out->has_cell = f.has_cell;
    out->has_time = f.has_time;
    out->first_time_ps = f.time_ps;
    out->first_step = f.step;
    if (s->gro && s->nframes > 1 && s->gro[1].has_time && f.has_time) {
        out->dt_ps = s->gro[1].time_ps - f.time_ps;
        if (f.step >= 0 && s->gro[1].step >= 0)
            out->step_interval = s->gro[1].step - f.step;
    }
    return MM_OK;
}

int mm_source_trajectory_info(const char *path, mm_source_summary *out, mm_err *err)
{
    const char *kind = trajectory_kind(path);
    mm_source t;
    size_t natoms = 0;
    if (!kind)
        return mm_err_set(err, MM_EINVAL, "%s: not a trajectory molmorph reads (DCD, XTC, TRR)",
                          path);
    memset(&t, 0, sizeof t);
    int rc = open_reader(&t, path, kind, &natoms, err);
    if (!rc) {
        memset(out, 0, sizeof *out);
        out->first_step = -1;
        if (t.kind == SRC_DCD)
            dcd_summary(t.dcd, out);
        else
            gmx_summary(&t, natoms, out);
    }
    mm_dcd_close(t.dcd);
    mm_xtc_close(t.xtc);
    mm_trr_close(t.trr);
    free(t.trr_frames);
    return rc;
}

void mm_frame_release(mm_frame *f)
{
    if (!f)
        return;
    mm_mol_free(f->owned);
    memset(f, 0, sizeof *f);
}

void mm_source_free(mm_source *s)
{
    if (!s)
        return;
    mm_mol_free(s->mol);
    mm_dcd_close(s->dcd);
    free(s->gro);
    mm_xtc_close(s->xtc);
    mm_trr_close(s->trr);
    free(s->trr_frames);
    for (size_t i = 0; i < s->nfiles; i++) {
        free(s->files[i]);
        mm_atomsel_free(s->sels[i]);
    }
    free(s->files);
    free(s->ks);
    free(s->sels);
    mm_atomsel_free(s->sel);
    free(s->top);
    free(s->format);
    free(s->name);
    free(s->model_done);
    free(s->stretched);
    free(s);
}
