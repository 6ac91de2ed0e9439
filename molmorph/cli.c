#include "molmorph/cli.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/alloc.h"
#include "core/elements.h"
#include "formats/read.h"
#include "formats/source.h"

int mm_cli_exit_code(int status)
{
    switch (status) {
    case MM_OK:
        return MM_CLI_EXIT_OK;
    case MM_EIO:
    case MM_EPARSE:
    case MM_EEMPTY:
    case MM_EINVAL:
    case MM_EUNSUP:
        return MM_CLI_EXIT_INPUT;
    default:
        return MM_CLI_EXIT_INTERNAL;
    }
}

int mm_cli_fail(const char *cmd, const mm_err *err)
{
    fprintf(stderr, "molmorph %s: %s\n", cmd, err->msg[0] ? err->msg : mm_err_name(err->code));
    return mm_cli_exit_code(err->code ? err->code : MM_EINTERNAL);
}

int mm_cli_usage(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "molmorph %s: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n(see 'molmorph %s --help')\n", cmd);
    return MM_CLI_EXIT_USAGE;
}

int mm_cli_double(const char *s, double *v)
{
    char *end;
    errno = 0;
    double d = strtod(s, &end);
    if (end == s || *end || errno || !isfinite(d))
        return -1;
    *v = d;
    return 0;
}

int mm_cli_int(const char *s, long lo, long hi, int *v)
{
    char *end;
    errno = 0;
    long d = strtol(s, &end, 10);
    if (end == s || *end || errno || d < lo || d > hi)
        return -1;
    *v = (int)d;
    return 0;
}

void mm_cli_input_opts_default(mm_cli_input_opts *o)
{
    memset(o, 0, sizeof *o);
    mm_policy_default(&o->policy);
}

int mm_cli_input_option(const char *cmd, int opt, const char *arg, mm_cli_input_opts *o)
{
    switch (opt) {
    case 'P':
        if (mm_cli_double(arg, &o->policy.probe) || o->policy.probe < 0 || o->policy.probe > 10)
            return mm_cli_usage(cmd, "--probe needs a radius in Å from 0 to 10, not '%s'", arg), -1;
        return 1;
    case 'M':
        if (mm_cli_int(arg, 1, 1000000, &o->policy.model))
            return mm_cli_usage(cmd, "--model needs a model number from 1, not '%s'", arg), -1;
        return 1;
    case 'C':
        o->policy.chains = arg;
        return 1;
    case 'W':
        o->policy.keep_water = 1;
        return 1;
    case 'H':
        o->policy.keep_hydrogens = 1;
        return 1;
    case 'F':
        if (strcmp(arg, "pdb") && strcmp(arg, "xyz") && strcmp(arg, "xyzr"))
            return mm_cli_usage(cmd, "--format is pdb, xyz or xyzr, not '%s'", arg), -1;
        o->format = arg;
        return 1;
    case 'q':
        o->quiet = 1;
        return 1;
    case 'U':
        o->no_unwrap = 1;
        return 1;
    case 'T':
        o->top = arg;
        return 1;
    case 'K':
        if (mm_cli_int(arg, 1, 100000000, &o->frame))
            return mm_cli_usage(cmd, "--frame needs a frame number from 1, not '%s'", arg), -1;
        return 1;
    default:
        return 0;
    }
}

int mm_cli_source_open(const char *cmd, const char *const *paths, size_t npaths,
                       const mm_cli_input_opts *o, mm_source **src, mm_err *err)
{
    int rc = mm_source_open(paths, npaths, o->top, o->format, src, err);
    if (!rc)
        mm_source_set_unwrap(*src, !o->no_unwrap);
    const char *w = rc ? NULL : mm_source_warning(*src);
    if (w && !o->quiet)
        fprintf(stderr, "molmorph %s: warning: %s: %s\n", cmd, paths[0], w);
    return rc;
}

void mm_cli_pbc_note(const char *cmd, const char *path, const mm_pbc_stats *st,
                     const char *stretched, const mm_cli_input_opts *o)
{
    if (o->quiet)
        return;
    if (st && st->molecules && st->frames > 1)
        fprintf(stderr,
                "molmorph %s: note: %s: made molecules whole across the periodic box in %zu "
                "frames (%zu molecules, %zu atoms moved in all; --no-unwrap to skip)\n",
                cmd, path, st->frames, st->molecules, st->atoms);
    else if (st && st->molecules)
        fprintf(stderr,
                "molmorph %s: note: %s: made %zu molecule%s whole across the periodic box "
                "(%zu atoms moved; --no-unwrap to skip)\n",
                cmd, path, st->molecules, st->molecules == 1 ? "" : "s", st->atoms);
    if (stretched)
        fprintf(stderr, "molmorph %s: warning: %s: %s\n", cmd, path, stretched);
}

void mm_cli_source_note(const char *cmd, const char *path, const mm_source *src,
                        const mm_cli_input_opts *o)
{
    mm_pbc_stats st;
    mm_source_pbc_stats(src, &st);
    mm_cli_pbc_note(cmd, path, &st, mm_source_stretched(src), o);
}

/* A single structure: made whole in its CRYST1 box, or, without a usable
 * box, checked for bonds stretched across one. */
static void single_pbc(const char *cmd, const char *path, const mm_cli_input_opts *o, mm_mol *m,
                       int model, mm_pbc_stats *st, mm_err *err, int *rc)
{
    mm_pbc_box box;
    char msg[800];
    if (m->has_cell && mm_pbc_box_from_cell(m->cell, &box)) {
        if (!o->no_unwrap && !(*rc = mm_pbc_unwrap_model(m, model, NULL, st, err)))
            mm_cli_pbc_note(cmd, path, st, NULL, o);
        return;
    }
    if (mm_pbc_stretched_warning(m, model, msg, sizeof msg))
        mm_cli_pbc_note(cmd, path, NULL, msg, o);
}

/* The molecule to use: the file itself, or one frame of it when --frame or
 * a DCD asks for that; *model is then the frame's model.  Either way its
 * molecules are made whole in the periodic box, when it has one. */
static int load_frame(const char *cmd, const char *path, const mm_cli_input_opts *o, mm_mol **m,
                      int *model, mm_pbc_stats *st, mm_err *err)
{
    if (!o->frame && !mm_source_is_dcd(path)) {
        int rc = mm_read(path, o->format, m, err);
        if (!rc && *model >= 1 && (size_t)*model <= (*m)->nmodels)
            single_pbc(cmd, path, o, *m, *model, st, err, &rc);
        if (rc) {
            mm_mol_free(*m);
            *m = NULL;
        }
        return rc;
    }
    mm_source *src;
    mm_frame f;
    int rc = mm_cli_source_open(cmd, &path, 1, o, &src, err);
    if (rc)
        return rc;
    rc = mm_source_frame(src, (size_t)(o->frame ? o->frame - 1 : 0), &f, err);
    if (!rc && !f.owned)
        rc = mm_mol_copy_model(f.mol, f.model, m, err);
    else if (!rc) {
        *m = f.owned;
        f.owned = NULL;
    }
    if (!rc) {
        mm_source_pbc_stats(src, st);
        mm_cli_source_note(cmd, path, src, o);
    }
    *model = 1;
    mm_frame_release(&f);
    mm_source_free(src);
    return rc;
}

int mm_cli_load(const char *cmd, const char *path, const mm_cli_input_opts *o, mm_mol **mol,
                mm_selection **sel, mm_spheres **sph)
{
    return mm_cli_load_pbc(cmd, path, o, mol, sel, sph, NULL);
}

int mm_cli_load_pbc(const char *cmd, const char *path, const mm_cli_input_opts *o, mm_mol **mol,
                    mm_selection **sel, mm_spheres **sph, mm_pbc_stats *pbc)
{
    mm_pbc_stats st = {0, 0, 0};
    mm_err err;
    mm_mol *m = NULL;
    mm_selection *s = NULL;
    mm_spheres *sp = NULL;
    char missing[256];
    mm_policy policy = o->policy;
    mm_err_clear(&err);
    int rc = load_frame(cmd, path, o, &m, &policy.model, &st, &err);
    if (!rc)
        rc = mm_select(m, &policy, &s, &err);
    if (!rc && sph)
        rc = mm_select_spheres(m, s, o->policy.probe, &sp, missing, sizeof missing, &err);
    if (rc) {
        mm_selection_free(s);
        mm_mol_free(m);
        return mm_cli_fail(cmd, &err);
    }
    if (sph && missing[0] && !o->quiet)
        fprintf(stderr, "molmorph %s: warning: %s: no Bondi radius for %s; using %.2f Å\n", cmd,
                path, missing, MM_DEFAULT_RADIUS);
    *mol = m;
    if (pbc)
        *pbc = st;
    if (sel)
        *sel = s;
    else
        mm_selection_free(s);
    if (sph)
        *sph = sp;
    return MM_CLI_EXIT_OK;
}
