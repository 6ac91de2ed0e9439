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

/* --frame picks one frame, a range several: together they are ambiguous. */
static int range_with_frame(const char *cmd, const mm_cli_input_opts *o)
{
    if (o->frame && (o->start || o->stop || o->step))
        return mm_cli_usage(cmd, "--frame K picks one frame; --start/--stop/--step pick a range: "
                            "give one or the other"), -1;
    return 1;
}

static int range_option(const char *cmd, int opt, const char *arg, mm_cli_input_opts *o)
{
    static const char *const names[] = {"--start", "--stop", "--step"};
    int *v = opt == MM_CLI_OPT_START ? &o->start : opt == MM_CLI_OPT_STOP ? &o->stop : &o->step;
    if (mm_cli_int(arg, 1, 100000000, v))
        return mm_cli_usage(cmd, "%s needs a whole number from 1, not '%s' (frames count from 1)",
                            names[opt - MM_CLI_OPT_START], arg), -1;
    if (o->start && o->stop && o->stop < o->start)
        return mm_cli_usage(cmd, "--stop %d comes before --start %d", o->stop, o->start), -1;
    return range_with_frame(cmd, o);
}

/* A repeated --model, --frame, --chain or --select: refused, since a
 * second value would silently replace the first (and in morph apply to
 * both inputs). */
static int repeated(const char *cmd, int bit, const char *name, mm_cli_input_opts *o)
{
    if (!(o->given & (unsigned)bit)) {
        o->given |= (unsigned)bit;
        return 0;
    }
    mm_cli_usage(cmd, "--%s given twice; an option holds one value for every input.  To give "
                 "each input its own, write it into the input: FILE@K for model or frame K, "
                 "'FILE{SELECTION}' for atoms (e.g. molmorph morph nmr.pdb@1 nmr.pdb@5, or "
                 "'x.pdb{chain A}' 'x.pdb{chain B}')", name);
    return -1;
}

static int select_option(const char *cmd, const char *arg, mm_cli_input_opts *o)
{
    mm_atomsel *sel;
    if (repeated(cmd, MM_CLI_GIVEN_SELECT, "select", o))
        return -1;
    if (mm_cli_select_compile(cmd, arg, "", &sel))
        return -1;
    mm_atomsel_free(sel);
    o->select = arg;
    return 1;
}

int mm_cli_input_option(const char *cmd, int opt, const char *arg, mm_cli_input_opts *o)
{
    if ((opt == 'M' && repeated(cmd, MM_CLI_GIVEN_MODEL, "model", o))
        || (opt == 'K' && repeated(cmd, MM_CLI_GIVEN_FRAME, "frame", o))
        || (opt == 'C' && repeated(cmd, MM_CLI_GIVEN_CHAIN, "chain", o)))
        return -1;
    switch (opt) {
    case MM_CLI_OPT_SELECT:
        return select_option(cmd, arg, o);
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
        if (strcmp(arg, "pdb") && strcmp(arg, "cif") && strcmp(arg, "xyz") && strcmp(arg, "xyzr")
            && strcmp(arg, "gro"))
            return mm_cli_usage(cmd, "--format is pdb, cif, xyz, xyzr or gro, not '%s'", arg), -1;
        o->format = arg;
        return 1;
    case MM_CLI_OPT_LABEL_IDS:
        o->label_ids = 1;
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
        return range_with_frame(cmd, o);
    case MM_CLI_OPT_START:
    case MM_CLI_OPT_STOP:
    case MM_CLI_OPT_STEP:
        return range_option(cmd, opt, arg, o);
    default:
        return 0;
    }
}

const char *mm_cli_input_format(const mm_cli_input_opts *o)
{
    if (!o->label_ids)
        return o->format;
    if (!o->format)
        return "+label";
    return strcmp(o->format, "cif") == 0 ? "cif+label" : o->format;
}

int mm_cli_source_open(const char *cmd, const char *const *paths, size_t npaths,
                       const mm_cli_input_opts *o, mm_source **src, mm_err *err)
{
    int rc = mm_source_open(paths, npaths, o->top, mm_cli_input_format(o), src, err);
    if (!rc && (o->start || o->stop || o->step)
        && (rc = mm_source_set_range(*src, o->start ? o->start : 1, o->stop,
                                     o->step ? o->step : 1, err))) {
        mm_source_free(*src);
        *src = NULL;
    }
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
 * a trajectory (DCD, XTC, TRR) asks for that; *model is then the frame's model.  Either way its
 * molecules are made whole in the periodic box, when it has one. */
static int load_frame(const char *cmd, const char *path, const mm_cli_input_opts *o, mm_mol **m,
                      int *model, mm_pbc_stats *st, mm_err *err)
{
    if (!o->frame && !mm_source_is_trajectory(path)) {
        int rc = mm_read(path, mm_cli_input_format(o), m, err);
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

int mm_cli_spec_parse(const char *cmd, const char *arg, mm_cli_spec *s)
{
    mm_source_input in;
    mm_err err;
    mm_err_clear(&err);
    memset(s, 0, sizeof *s);
    int rc = mm_source_input_parse(arg, &in, &err);
    if (rc == MM_EINVAL)
        return mm_cli_usage(cmd, "%s", err.msg);
    if (rc)
        return mm_cli_fail(cmd, &err);
    s->k = in.k;
    if (strlen(in.path) >= sizeof s->path || (in.select && strlen(in.select) >= sizeof s->select)) {
        mm_source_input_clear(&in);
        return mm_cli_usage(cmd, "%.40s...: longer than %zu characters", arg, sizeof s->path - 1);
    }
    snprintf(s->path, sizeof s->path, "%s", in.path);
    snprintf(s->select, sizeof s->select, "%s", in.select ? in.select : "");
    mm_source_input_clear(&in);
    return 0;
}

static int compile_one(const char *cmd, const char *where, const char *text, mm_atomsel **out)
{
    mm_err err;
    mm_err_clear(&err);
    int rc = mm_atomsel_compile(text, out, &err);
    if (rc == MM_EPARSE)
        return mm_cli_usage(cmd, "%s: %s", where, err.msg);
    return rc ? mm_cli_fail(cmd, &err) : 0;
}

int mm_cli_select_compile(const char *cmd, const char *global, const char *local,
                          mm_atomsel **out)
{
    mm_atomsel *g = NULL, *l = NULL;
    int r = global ? compile_one(cmd, "--select", global, &g) : 0;
    if (!r && local && *local)
        r = compile_one(cmd, "{SELECTION}", local, &l);
    if (r || !g || !l) {
        *out = r ? NULL : g ? g : l;
        if (r)
            mm_atomsel_free(g);
        return r;
    }
    /* Both: one expression "(global) and (local)", each already checked. */
    size_t n = strlen(global) + strlen(local) + 12;
    char *both = mm_alloc_array(n, 1);
    if (both)
        snprintf(both, n, "(%s) and (%s)", global, local);
    mm_atomsel_free(g);
    mm_atomsel_free(l);
    r = both ? compile_one(cmd, "--select", both, out)
             : (fprintf(stderr, "molmorph %s: out of memory\n", cmd), MM_CLI_EXIT_INTERNAL);
    free(both);
    return r;
}

int mm_cli_inputs_check(const char *cmd, const char *const *args, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        mm_cli_spec spec;
        mm_atomsel *sel = NULL;
        int r = mm_cli_spec_parse(cmd, args[i], &spec);
        if (!r)
            r = mm_cli_select_compile(cmd, NULL, spec.select, &sel);
        mm_atomsel_free(sel);
        if (r)
            return r;
    }
    return 0;
}

/* The input's own options: @K as --frame K, {SELECTION} with --select. */
static int spec_options(const char *cmd, const char *arg, const mm_cli_input_opts *o,
                        mm_cli_spec *spec, mm_cli_input_opts *own, mm_atomsel **sel)
{
    int r = mm_cli_spec_parse(cmd, arg, spec);
    if (r)
        return r;
    *own = *o;
    if (spec->k && (o->frame || (o->given & MM_CLI_GIVEN_MODEL)))
        return mm_cli_usage(cmd, "%s: @%d and --%s both choose the model; give one", arg,
                            spec->k, o->frame ? "frame" : "model");
    if (spec->k)
        own->frame = spec->k;
    if ((r = mm_cli_select_compile(cmd, o->select, spec->select, sel)))
        return r;
    own->policy.select = *sel;
    return 0;
}

int mm_cli_load(const char *cmd, const char *arg, const mm_cli_input_opts *o, mm_mol **mol,
                mm_selection **sel, mm_spheres **sph)
{
    return mm_cli_load_pbc(cmd, arg, o, mol, sel, sph, NULL);
}

int mm_cli_load_pbc(const char *cmd, const char *arg, const mm_cli_input_opts *o, mm_mol **mol,
                    mm_selection **sel, mm_spheres **sph, mm_pbc_stats *pbc)
{
    if (o->start || o->stop || o->step)
        return mm_cli_usage(cmd, "--start/--stop/--step select frames for track, render and view; "
                            "here use --frame K");
    mm_pbc_stats st = {0, 0, 0};
    mm_err err;
    mm_mol *m = NULL;
    mm_selection *s = NULL;
    mm_spheres *sp = NULL;
    mm_atomsel *as = NULL;
    char missing[256];
    mm_cli_spec *spec = malloc(sizeof *spec);
    mm_cli_input_opts own;
    if (!spec)
        return fprintf(stderr, "molmorph %s: out of memory\n", cmd), MM_CLI_EXIT_INTERNAL;
    int r = spec_options(cmd, arg, o, spec, &own, &as);
    if (r) {
        free(spec);
        return r;
    }
    const char *path = spec->path;
    mm_policy policy = own.policy;
    mm_err_clear(&err);
    int rc = load_frame(cmd, path, &own, &m, &policy.model, &st, &err);
    if (!rc)
        rc = mm_select(m, &policy, &s, &err);
    if (!rc && sph)
        rc = mm_select_spheres(m, s, o->policy.probe, &sp, missing, sizeof missing, &err);
    mm_atomsel_free(as);
    if (rc) {
        free(spec);
        mm_selection_free(s);
        mm_mol_free(m);
        return mm_cli_fail(cmd, &err);
    }
    if (sph && missing[0] && !o->quiet)
        fprintf(stderr, "molmorph %s: warning: %s: no Bondi radius for %s; using %.2f Å\n", cmd,
                path, missing, MM_DEFAULT_RADIUS);
    free(spec);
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

int mm_cli_out_format(const char *cmd, const char *what, const char *path, unsigned accept,
                      mm_write_kind deflt, const mm_write_format **fmt)
{
    char label[64];
    mm_err err;
    snprintf(label, sizeof label, "%s %s", cmd, what);
    if (mm_write_format_of(path, accept, deflt, label, fmt, &err) == MM_OK)
        return 0;
    return mm_cli_usage(cmd, "%s", err.msg);
}
