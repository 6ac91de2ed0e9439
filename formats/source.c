#include "formats/source.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "core/alloc.h"
#include "formats/dcd.h"
#include "formats/lines.h"
#include "formats/read.h"

enum { SRC_MODELS, SRC_DCD, SRC_LIST };

struct mm_source {
    int kind;
    mm_mol *mol;        /* the models, or the DCD's topology */
    mm_dcd *dcd;
    char **files;       /* SRC_LIST */
    int *ks;            /* each file's @K, 0 for none */
    mm_atomsel **sels;  /* each file's {SELECTION}, NULL for none */
    size_t nfiles;
    mm_atomsel *sel;    /* the single input's {SELECTION} (SRC_MODELS, SRC_DCD) */
    char *top;          /* for DCD entries of a list */
    char *format;
    char *name;         /* the first input path, for labels */
    size_t nframes;
};

static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), k = strlen(ext);
    return n > k && strcasecmp(path + n - k, ext) == 0;
}

int mm_source_is_dcd(const char *path)
{
    return has_ext(path, ".dcd");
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

static int open_dcd(mm_source *s, const char *path, const char *top, mm_err *err)
{
    if (!top)
        return mm_err_set(err, MM_EINVAL, "%s: a DCD trajectory needs its topology (--top FILE.pdb)",
                          path);
    int rc = mm_read(top, NULL, &s->mol, err);
    if (!rc)
        rc = mm_dcd_open(path, &s->dcd, err);
    if (rc)
        return rc;
    if (mm_dcd_natoms(s->dcd) != s->mol->models[0].count)
        return mm_err_set(err, MM_EINVAL, "%s: %zu atoms per frame, but the topology %s has %zu",
                          path, mm_dcd_natoms(s->dcd), top, s->mol->models[0].count);
    s->kind = SRC_DCD;
    s->nframes = mm_dcd_nframes(s->dcd);
    return MM_OK;
}

/* One input as a source of its own frames: a DCD with top, a list file,
 * or a multi-model/multi-frame file. */
static int open_single(mm_source *s, const char *path, const char *top, const char *format,
                       mm_err *err)
{
    int rc;
    if (mm_source_is_dcd(path))
        return open_dcd(s, path, top, err);
    if (has_ext(path, ".txt") || has_ext(path, ".list")) {
        s->kind = SRC_LIST;
        rc = read_list(s, path, err);
        s->nframes = s->nfiles;
        return rc;
    }
    s->kind = SRC_MODELS;
    rc = mm_read(path, format, &s->mol, err);
    if (!rc)
        s->nframes = s->mol->nmodels;
    return rc;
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
    if (rc) {
        mm_source_free(s);
        return rc;
    }
    *out = s;
    return MM_OK;
}

size_t mm_source_nframes(const mm_source *s)
{
    return s->nframes;
}

const char *mm_source_warning(const mm_source *s)
{
    return s->dcd ? mm_dcd_warning(s->dcd) : NULL;
}

int mm_source_fixed_atoms(const mm_source *s)
{
    return s->kind != SRC_LIST;
}

static int dcd_frame(mm_source *s, size_t k, mm_frame *f, mm_err *err)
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
    if ((rc = mm_dcd_read_frame(s->dcd, k, xyz, NULL, err)) == MM_OK)
        for (size_t i = 0; i < m->natoms; i++)
            memcpy(m->atoms[i].xyz, xyz + 3 * i, 3 * sizeof *xyz);
    free(xyz);
    if (rc) {
        mm_mol_free(m);
        return rc;
    }
    f->mol = f->owned = m;
    f->model = 1;
    return MM_OK;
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
    if (!s->ks[k] && !mm_source_is_dcd(path)) {
        rc = mm_read(path, s->format, &m, err);
    } else {
        mm_source *one = calloc(1, sizeof *one);
        mm_frame sub;
        rc = one && (!s->format || (one->format = strdup(s->format)))
            && (one->name = strdup(path)) ? MM_OK : mm_err_set(err, MM_ENOMEM, "out of memory");
        if (!rc)
            rc = open_single(one, path, s->top, s->format, err);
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
    if (s->ks[k])
        snprintf(f->label, sizeof f->label, "%s@%d", path, s->ks[k]);
    else
        snprintf(f->label, sizeof f->label, "%s", path);
    return MM_OK;
}

int mm_source_frame(mm_source *s, size_t k, mm_frame *f, mm_err *err)
{
    int rc = MM_OK;
    memset(f, 0, sizeof *f);
    if (k >= s->nframes)
        return mm_err_set(err, MM_EINVAL, "no frame %zu (the input has %zu)", k + 1, s->nframes);
    if (s->kind == SRC_MODELS) {
        f->mol = s->mol;
        f->model = (int)k + 1;
        snprintf(f->label, sizeof f->label, "%s#%zu", s->mol->source, k + 1);
    } else if (s->kind == SRC_DCD) {
        rc = dcd_frame(s, k, f, err);
        snprintf(f->label, sizeof f->label, "%s#%zu", s->name, k + 1);
    } else {
        return list_frame(s, k, f, err);
    }
    f->select = s->sel;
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
    free(s);
}
