/* molmorph/cli.h — what the subcommands share: the command table, the atom
 * policy options, safe output files and the mapping from status codes to
 * exit codes.  Subcommands print to stdout/stderr; only main.c exits.
 */
#ifndef MM_CLI_H
#define MM_CLI_H

#include <getopt.h>
#include <stdio.h>

#include "core/mol.h"
#include "core/select.h"
#include "core/spheres.h"
#include "formats/outfile.h"
#include "formats/source.h"
#include "formats/write.h"

enum { MM_CLI_EXIT_OK = 0, MM_CLI_EXIT_USAGE = 1, MM_CLI_EXIT_INPUT = 2, MM_CLI_EXIT_INTERNAL = 3 };

typedef struct mm_cli_command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
    void (*help)(FILE *out);
} mm_cli_command;

/* The subcommands, NULL-terminated (defined in main.c). */
const mm_cli_command *mm_cli_commands(void);

/* Exit code for a library status. */
int mm_cli_exit_code(int status);

/* Prints "molmorph CMD: message" for a failed status and returns its exit
 * code. */
int mm_cli_fail(const char *cmd, const mm_err *err);

/* Prints a usage error and returns MM_CLI_EXIT_USAGE. */
int mm_cli_usage(const char *cmd, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* Input options every structure-reading command takes. */
typedef struct mm_cli_input_opts {
    mm_policy policy;     /* policy.select is set only while a command runs */
    const char *format;
    int label_ids;        /* --label-ids: mmCIF label ids (mm_cli_input_format) */
    const char *top;      /* topology for a DCD (--top) */
    int frame;            /* --frame K, 1-based; 0 when not given */
    int start, stop, step; /* --start/--stop/--step (1-based, inclusive); 0 when not given */
    int quiet;
    const char *select;   /* --select EXPR (core/atomsel.h), NULL when not given */
    unsigned given;       /* MM_CLI_GIVEN_* of the options seen, to refuse repeats */
    int no_unwrap;        /* --no-unwrap: leave molecules broken across the box */
} mm_cli_input_opts;

/* Long options without a short letter take codes above any character. */
#define MM_CLI_OPT_LABEL_IDS 0x1001
enum { MM_CLI_OPT_START = 0x101, MM_CLI_OPT_STOP, MM_CLI_OPT_STEP };
enum { MM_CLI_GIVEN_MODEL = 1, MM_CLI_GIVEN_FRAME = 2, MM_CLI_GIVEN_CHAIN = 4,
       MM_CLI_GIVEN_SELECT = 8 };

/* getopt's value for --select: not a character, and not one whose low byte
 * is 0 (some commands test options with strchr). */
#define MM_CLI_OPT_SELECT 0x111

#define MM_CLI_INPUT_LONGOPTS                                    \
    {"probe", required_argument, NULL, 'P'},                 \
    {"model", required_argument, NULL, 'M'},                 \
    {"chain", required_argument, NULL, 'C'},                 \
    {"select", required_argument, NULL, MM_CLI_OPT_SELECT},  \
    {"keep-water", no_argument, NULL, 'W'},                  \
    {"keep-hydrogens", no_argument, NULL, 'H'},              \
    {"format", required_argument, NULL, 'F'},                \
    {"label-ids", no_argument, NULL, MM_CLI_OPT_LABEL_IDS},  \
    {"top", required_argument, NULL, 'T'},                   \
    {"frame", required_argument, NULL, 'K'},                 \
    {"start", required_argument, NULL, MM_CLI_OPT_START},    \
    {"stop", required_argument, NULL, MM_CLI_OPT_STOP},      \
    {"step", required_argument, NULL, MM_CLI_OPT_STEP},      \
    {"quiet", no_argument, NULL, 'q'},                       \
    {"no-unwrap", no_argument, NULL, 'U'},                   \
    {"help", no_argument, NULL, 'h'}

#define MM_CLI_INPUT_HELP                                                        \
    "  --probe P          add P Å to every radius (default 0; 1.4 = water)\n" \
    MM_CLI_INPUT_HELP_NO_PROBE
/* The input options' help without its --probe line, for a command with
 * another default probe (voids). */
#define MM_CLI_INPUT_HELP_NO_PROBE                                               \
    "  --model N          use model N, 1-based (default 1)\n"                 \
    "  --chain IDS        keep only these chains: A,BC (ids), or AB (A and B,\n" \
    "                     unless the file has a chain AB)\n"                \
    "  --select EXPR      keep only the atoms EXPR selects, e.g. 'protein and not\n" \
    "                     resid 1-5' (README, Selections); per input: FILE@K\n" \
    "                     (model or frame K) and 'FILE{EXPR}'\n"                 \
    "  --keep-water       keep water (HOH WAT H2O DOD TIP3 TIP4 SOL SPC)\n"   \
    "  --keep-hydrogens   keep hydrogen atoms\n"                              \
    "  --format F         pdb, cif, xyz, xyzr or gro (default: from the name/content)\n" \
    "  --label-ids        mmCIF: label_asym/seq/comp/atom_id, not the author ids\n" \
    "  --top TOP          topology (PDB, mmCIF, GRO or PSF) of a DCD, XTC or TRR\n" \
    "  --frame K          use frame K (1-based) of a trajectory, multi-model\n" \
    "                     PDB, multi-frame XYZ or list of files (.txt)\n"   \
    "  --start A, --stop B, --step S\n"                                   \
    "                     frames A, A+S, ... up to B of a trajectory (1-based,\n" \
    "                     inclusive, as --frame counts; defaults 1, last, 1)\n" \
    "  --no-unwrap        leave molecules broken across the periodic box as\n" \
    "                     they are (default: made whole when a box is known)\n" \
    "  -q, --quiet        no warnings or progress on stderr\n"                \
    "  -h, --help         this help\n"

void mm_cli_input_opts_default(mm_cli_input_opts *o);

/* The format string for mm_read/mm_source_open: --format, with "+label"
 * added for --label-ids (formats/read.h). */
const char *mm_cli_input_format(const mm_cli_input_opts *o);

/* Handles one of the MM_CLI_INPUT_LONGOPTS; returns 1 if handled, 0 if the
 * option is not an input option, -1 on a bad value (message printed). */
int mm_cli_input_option(const char *cmd, int opt, const char *arg, mm_cli_input_opts *o);

/* An input argument split into its parts: PATH[@K][{SELECTION}] (":{" is
 * accepted for "{").  An argument that exists as a file as written is all
 * path.  Fixed buffers: longer parts are a usage error. */
typedef struct mm_cli_spec {
    char path[4096];
    int k;                /* @K (model or frame, 1-based), 0 when absent */
    char select[2048];    /* "" when absent */
} mm_cli_spec;

/* Splits arg into *s; on a malformed argument prints a usage error and
 * returns its exit code, else 0. */
int mm_cli_spec_parse(const char *cmd, const char *arg, mm_cli_spec *s);

/* Compiles the selection of --select (global, may be NULL) and of the
 * input (local, may be ""): both must hold.  *out is NULL when there is
 * neither.  On a syntax error prints "molmorph CMD: WHERE: unexpected 'x'
 * at column N" and returns the usage exit code, else 0; the caller frees
 * *out with mm_atomsel_free. */
int mm_cli_select_compile(const char *cmd, const char *global, const char *local,
                          mm_atomsel **out);

/* Checks the per-input parts (@K, {SELECTION}) of the command line's
 * inputs, so that a malformed one is a usage error (exit 1) before any
 * file is read; returns 0 or the exit code (message printed). */
int mm_cli_inputs_check(const char *cmd, const char *const *args, size_t n);

/* Reads path, applies the policy and makes spheres.  path may carry @K and
 * {SELECTION} (mm_cli_spec).  Warnings (elements
 * without a Bondi radius) go to stderr unless quiet.  On failure prints the
 * message and returns the exit code; on success returns 0 and the caller
 * owns *mol, *sel and *sph. */
int mm_cli_load(const char *cmd, const char *path, const mm_cli_input_opts *o, mm_mol **mol,
                mm_selection **sel, mm_spheres **sph);

/* Opens a frame source (mm_source_open), restricts it to --start/--stop/
 * --step when given, and prints its warning, if any, to stderr unless
 * o->quiet.  On failure fills err and returns the status. */
/* mm_cli_load that also gives what unwrapping across the periodic box did
 * (pbc may be NULL).  The note (molecules made whole) or the warning
 * (stretched bonds without a box) goes to stderr once, unless quiet. */
int mm_cli_load_pbc(const char *cmd, const char *path, const mm_cli_input_opts *o, mm_mol **mol,
                    mm_selection **sel, mm_spheres **sph, mm_pbc_stats *pbc);

/* Prints, unless o->quiet, the note on what unwrapping did (when it moved
 * atoms) and the warning on stretched bonds (when stretched is not NULL). */
void mm_cli_pbc_note(const char *cmd, const char *path, const mm_pbc_stats *st,
                     const char *stretched, const mm_cli_input_opts *o);

/* mm_cli_pbc_note for what a source did over the frames read so far. */
void mm_cli_source_note(const char *cmd, const char *path, const mm_source *src,
                        const mm_cli_input_opts *o);

/* Opens a frame source (mm_source_open) and prints its warning, if any, to
 * stderr unless o->quiet; unwrapping follows o->no_unwrap.  On failure fills err and returns the status. */
int mm_cli_source_open(const char *cmd, const char *const *paths, size_t npaths,
                       const mm_cli_input_opts *o, mm_source **src, mm_err *err);

/* An output that is either stdout ("-" or NULL) or a file written by the
 * rules of formats/outfile.h: a regular file (or a symbolic link's target)
 * through a temporary renamed into place, a device or FIFO directly.  The
 * CLI defers every rename to the end of the command (mm_cli_outputs_finish),
 * so a failed or interrupted run leaves nothing new and nothing half-written
 * behind.  f is a stdio stream whose write errors are kept with their
 * reason. */
typedef struct mm_cli_out {
    FILE *f;
    mm_outfile file;
} mm_cli_out;

int mm_cli_out_open(const char *path, mm_cli_out *o, mm_err *err);
int mm_cli_out_commit(mm_cli_out *o, mm_err *err);
void mm_cli_out_abort(mm_cli_out *o);

/* Ends an output whose writer returned rc: commits it when rc is 0, else
 * discards it; when the stream saw a write error the message becomes
 * "PATH: write error: REASON" whatever the writer said.  Returns the status. */
int mm_cli_out_done(mm_cli_out *o, int rc, mm_err *err);

/* The hooks that register every temporary file with the CLI (for the signal
 * handler) and defer its rename to mm_cli_outputs_finish; for viz/image.h. */
const mm_outfile_hooks *mm_cli_out_hooks(void);

/* Called by main() before a command runs: on SIGINT, SIGTERM, SIGHUP and
 * SIGPIPE every registered temporary file is removed and the process dies of
 * the signal.  Also checks that the OpenMP threads can be started, falling
 * back to one thread (with a warning) when they cannot. */
void mm_cli_init(void);

/* Called by main() with the command's exit code: on 0 renames every finished
 * temporary onto its target, in the order they were created, with the
 * signals above held off so that they all land or none does; otherwise
 * removes them.  Returns the exit code (2 after a failed rename, with the
 * message printed). */
int mm_cli_outputs_finish(const char *cmd, int code);

/* The format of an output path (formats/write.h) among the kinds in
 * accept, deflt for stdout and devices; 0, or prints the usage error
 * naming the accepted extensions and returns MM_CLI_EXIT_USAGE.  what
 * names the option ("-o"). */
int mm_cli_out_format(const char *cmd, const char *what, const char *path, unsigned accept,
                      mm_write_kind deflt, const mm_write_format **fmt);

/* Parses a finite double / an int in [lo, hi]; 0 on success. */
int mm_cli_double(const char *s, double *v);
int mm_cli_int(const char *s, long lo, long hi, int *v);

#endif
