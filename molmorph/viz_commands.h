/* molmorph/viz_commands.h — the commands that render (render, view, plot).
 *
 * They live in a plugin, bin/molmorph-viz.so, with the VTK and
 * OpenImageIO adapters, because those libraries (over 300 shared objects
 * with their static initialisers) would otherwise cost every molmorph
 * command half a second and 150 MB at start-up.  The plugin exports one
 * symbol, mm_viz_plugin (MM_API: everything else is hidden), returning its
 * command table; molmorph/viz_plugin.c loads it on first use.  The plugin
 * links libmolmorph.so (and its own copy of molmorph/cli.c), so it needs
 * nothing from the executable that loads it.
 *
 * Besides the commands, the table charts a tracking report in memory
 * (plot_report), so that `track --plot` and `morph` need neither a
 * temporary file nor a made-up command line.
 */
#ifndef MM_VIZ_COMMANDS_H
#define MM_VIZ_COMMANDS_H

#include <jansson.h>
#include <stdio.h>

#include "core/api.h"
#include "core/err.h"
#include "formats/outfile.h"

/* Bumped whenever the table below changes shape. */
#define MM_CLI_VIZ_ABI 3

/* The chart of a tracking report: size in pixels, how many of the largest
 * tracks get their own line (0 to 6), and the upper chart's title (NULL:
 * the report's "source"). */
typedef struct mm_cli_viz_plot_opts {
    int width, height;
    int ntracks;
    const char *title;
} mm_cli_viz_plot_opts;

/* The commands take the executable's output hooks (molmorph/cli_out.c), so
 * that the temporaries the plugin writes are registered with the one signal
 * handler of the process and committed with the command's other outputs. */
typedef struct mm_cli_viz_table {
    int abi;
    int (*render)(int argc, char **argv, const mm_outfile_hooks *hooks);
    void (*help_render)(FILE *out);
    int (*view)(int argc, char **argv, const mm_outfile_hooks *hooks);
    void (*help_view)(FILE *out);
    int (*plot)(int argc, char **argv, const mm_outfile_hooks *hooks);
    void (*help_plot)(FILE *out);
    /* Charts report (a `track --json` report as JSON; borrowed) into the
     * image outpath; name goes into messages and is the title's last
     * resort; o NULL: the defaults (800x600, 3 tracks, no title).  MM_OK,
     * or a status with err filled. */
    int (*plot_report)(const json_t *report, const char *name, const char *outpath,
                       const mm_cli_viz_plot_opts *o, const mm_outfile_hooks *hooks, mm_err *err);
} mm_cli_viz_table;

MM_API const mm_cli_viz_table *mm_viz_plugin(void);

int mm_cli_viz_cmd_render(int argc, char **argv, const mm_outfile_hooks *hooks);
void mm_cli_viz_help_render(FILE *out);
int mm_cli_viz_cmd_view(int argc, char **argv, const mm_outfile_hooks *hooks);
void mm_cli_viz_help_view(FILE *out);
int mm_cli_viz_cmd_plot(int argc, char **argv, const mm_outfile_hooks *hooks);
void mm_cli_viz_help_plot(FILE *out);
void mm_cli_viz_plot_opts_default(mm_cli_viz_plot_opts *o);
int mm_cli_viz_plot_report(const json_t *report, const char *name, const char *outpath,
                       const mm_cli_viz_plot_opts *o, const mm_outfile_hooks *hooks, mm_err *err);

/* The executable's side: loads the plugin and calls plot_report (the
 * plugin's message in err when it cannot be loaded). */
int mm_cli_plot_report(const json_t *report, const char *name, const char *outpath,
                       const mm_cli_viz_plot_opts *o, mm_err *err);

#endif
