/* molmorph/commands.h — one run/help pair per subcommand (cmd_<name>.c).
 * run takes argv with the command name as argv[0] and returns an exit code. */
#ifndef MM_COMMANDS_H
#define MM_COMMANDS_H

#include <stdio.h>

int mm_cli_cmd_info(int argc, char **argv);
void mm_cli_help_info(FILE *out);
int mm_cli_cmd_spheres(int argc, char **argv);
void mm_cli_help_spheres(FILE *out);
int mm_cli_cmd_hierarchy(int argc, char **argv);
void mm_cli_help_hierarchy(FILE *out);
int mm_cli_cmd_voids(int argc, char **argv);
void mm_cli_help_voids(FILE *out);
int mm_cli_cmd_cavities(int argc, char **argv);
void mm_cli_help_cavities(FILE *out);
int mm_cli_cmd_tunnels(int argc, char **argv);
void mm_cli_help_tunnels(FILE *out);
int mm_cli_cmd_track(int argc, char **argv);
void mm_cli_help_track(FILE *out);
int mm_cli_cmd_morph(int argc, char **argv);
void mm_cli_help_morph(FILE *out);
int mm_cli_cmd_render(int argc, char **argv);
void mm_cli_help_render(FILE *out);
int mm_cli_cmd_view(int argc, char **argv);
void mm_cli_help_view(FILE *out);
int mm_cli_cmd_plot(int argc, char **argv);
void mm_cli_help_plot(FILE *out);
int mm_cli_cmd_build_demo(int argc, char **argv);
void mm_cli_help_build_demo(FILE *out);

#endif
