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
    mm_policy policy;
    const char *format;
    const char *top;      /* topology for a DCD (--top) */
    int frame;            /* --frame K, 1-based; 0 when not given */
    int quiet;
    int no_unwrap;        /* --no-unwrap: leave molecules broken across the box */
} mm_cli_input_opts;

#define MM_CLI_INPUT_LONGOPTS                                    \
    {"probe", required_argument, NULL, 'P'},                 \
    {"model", required_argument, NULL, 'M'},                 \
    {"chain", required_argument, NULL, 'C'},                 \
    {"keep-water", no_argument, NULL, 'W'},                  \
    {"keep-hydrogens", no_argument, NULL, 'H'},              \
    {"format", required_argument, NULL, 'F'},                \
    {"top", required_argument, NULL, 'T'},                   \
    {"frame", required_argument, NULL, 'K'},                 \
    {"quiet", no_argument, NULL, 'q'},                       \
    {"no-unwrap", no_argument, NULL, 'U'},                   \
    {"help", no_argument, NULL, 'h'}

#define MM_CLI_INPUT_HELP                                                        \
    "  --probe P          add P Å to every radius (default 0; 1.4 = water)\n" \
    "  --model N          use model N, 1-based (default 1)\n"                 \
    "  --chain IDS        keep only these chains (e.g. A or AB)\n"            \
    "  --keep-water       keep water (HOH WAT H2O DOD TIP3 TIP4 SOL SPC)\n"   \
    "  --keep-hydrogens   keep hydrogen atoms\n"                              \
    "  --format F         pdb, xyz or xyzr (default: from the name/content)\n" \
    "  --top TOP          topology (PDB) for a DCD trajectory\n"            \
    "  --frame K          use frame K (1-based) of a trajectory, multi-model\n" \
    "                     PDB, multi-frame XYZ or list of files (.txt)\n"   \
    "  --no-unwrap        leave molecules broken across the periodic box as\n" \
    "                     they are (default: made whole when a box is known)\n" \
    "  -q, --quiet        no warnings or progress on stderr\n"                \
    "  -h, --help         this help\n"

void mm_cli_input_opts_default(mm_cli_input_opts *o);

/* Handles one of the MM_CLI_INPUT_LONGOPTS; returns 1 if handled, 0 if the
 * option is not an input option, -1 on a bad value (message printed). */
int mm_cli_input_option(const char *cmd, int opt, const char *arg, mm_cli_input_opts *o);

/* Reads path, applies the policy and makes spheres.  Warnings (elements
 * without a Bondi radius) go to stderr unless quiet.  On failure prints the
 * message and returns the exit code; on success returns 0 and the caller
 * owns *mol, *sel and *sph. */
int mm_cli_load(const char *cmd, const char *path, const mm_cli_input_opts *o, mm_mol **mol,
                mm_selection **sel, mm_spheres **sph);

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

/* Parses a finite double / an int in [lo, hi]; 0 on success. */
int mm_cli_double(const char *s, double *v);
int mm_cli_int(const char *s, long lo, long hi, int *v);

#endif
