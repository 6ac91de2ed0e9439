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
 */
#ifndef MM_VIZ_COMMANDS_H
#define MM_VIZ_COMMANDS_H

#include <stdio.h>

#include "core/api.h"

/* Bumped whenever the table below changes shape. */
#define MM_VIZ_ABI 1

typedef struct mm_viz_table {
    int abi;
    int (*render)(int argc, char **argv);
    void (*help_render)(FILE *out);
    int (*view)(int argc, char **argv);
    void (*help_view)(FILE *out);
    int (*plot)(int argc, char **argv);
    void (*help_plot)(FILE *out);
} mm_viz_table;

MM_API const mm_viz_table *mm_viz_plugin(void);

int mm_viz_cmd_render(int argc, char **argv);
void mm_viz_help_render(FILE *out);
int mm_viz_cmd_view(int argc, char **argv);
void mm_viz_help_view(FILE *out);
int mm_viz_cmd_plot(int argc, char **argv);
void mm_viz_help_plot(FILE *out);

#endif
