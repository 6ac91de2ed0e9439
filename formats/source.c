#include "formats/source.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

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
    size_t nfiles;
    char *format;
    char *name;         /* the first input path, for labels */
    const char *fmt;    /* the input's format name (static) */
    size_t nframes;     /* frames in the input */
    size_t first, step, count;  /* the range view: frames first + i * step, i < count */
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

static int add_file(mm_source *s, const char *dir, const char *name, mm_err *err)
{
    char **nf = mm_realloc_array(s->files, s->nfiles + 1, sizeof *nf);
    if (!nf)
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    s->files = nf;
    size_t n = strlen(dir) + strlen(name) + 2;
    if (!(s->files[s->nfiles] = mm_alloc_array(n, 1)))
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    snprintf(s->files[s->nfiles], n, "%s%s%s", dir, *dir ? "/" : "", name);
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
        if ((rc = add_file(s, name[0] == '/' ? "" : dir, name, err)))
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

int mm_source_open(const char *const *paths, size_t npaths, const char *top,
                   const char *format, mm_source **out, mm_err *err)
{
    int rc = MM_OK;
    mm_source *s = calloc(1, sizeof *s);
    if (!s || (format && !(s->format = strdup(format))) || (npaths && !(s->name = strdup(paths[0])))) {
        mm_source_free(s);
        return mm_err_set(err, MM_ENOMEM, "out of memory");
    }
    if (npaths == 0) {
        rc = mm_err_set(err, MM_EINVAL, "no input");
    } else if (npaths == 1 && mm_source_is_trajectory(paths[0])) {
        rc = open_trajectory(s, paths[0], top, err);
    } else if (npaths == 1 && (has_ext(paths[0], ".txt") || has_ext(paths[0], ".list"))) {
        s->kind = SRC_LIST;
        rc = read_list(s, paths[0], err);
        s->nframes = s->nfiles;
    } else if (npaths == 1) {
        rc = open_models(s, paths[0], format, err);
    } else {
        s->kind = SRC_LIST;
        for (size_t i = 0; i < npaths && !rc; i++)
            rc = add_file(s, "", paths[i], err);
        s->nframes = s->nfiles;
    }
    if (s->kind == SRC_LIST)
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
        mm_mol *m;
        if ((rc = mm_read(s->files[k], s->format, &m, err)) == MM_OK) {
            f->mol = f->owned = m;
            f->model = 1;
            f->has_cell = m->has_cell;
            memcpy(f->cell, m->cell, sizeof f->cell);
            snprintf(f->label, sizeof f->label, "%s", s->files[k]);
        }
    }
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
    for (size_t i = 0; i < s->nfiles; i++)
        free(s->files[i]);
    free(s->files);
    free(s->format);
    free(s->name);
    free(s);
}
