/* molmorph — compare, match and morph molecular conformations.
 * The entry point: dispatches to the subcommands and turns their return
 * values into the process exit status.  The only file that calls exit(). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/version.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"

static const mm_cli_command commands[] = {
    {"info", mm_cli_cmd_info, "models, chains, residues, elements and what the atom policy keeps",
     mm_cli_help_info},
    {"spheres", mm_cli_cmd_spheres, "the spheres the atom policy yields, as x y z r", mm_cli_help_spheres},
    {"morph", mm_cli_cmd_morph, "match two conformations and write the interpolated trajectory",
     mm_cli_help_morph},
    {"voids", mm_cli_cmd_voids, "beta0/beta1/beta2 of the union of spheres and every enclosed void",
     mm_cli_help_voids},
    {"cavities", mm_cli_cmd_cavities, "voids, pockets and tunnels that hold a probe, ranked by persistence",
     mm_cli_help_cavities},
    {"tunnels", mm_cli_cmd_tunnels, "the tunnels a probe passes: bottleneck, openings, length, lining",
     mm_cli_help_tunnels},
    {"track", mm_cli_cmd_track, "follow voids frame by frame along a trajectory or ensemble",
     mm_cli_help_track},
    {"hierarchy", mm_cli_cmd_hierarchy, "the hierarchy of spheres with beta1/beta2 signatures",
     mm_cli_help_hierarchy},
    {"render", mm_cli_cmd_render, "draw a structure or a trajectory to an image, GIF or film strip",
     mm_cli_help_render},
    {"view", mm_cli_cmd_view, "an interactive window with time and level-of-detail sliders",
     mm_cli_help_view},
    {"plot", mm_cli_cmd_plot, "chart betti numbers and void volumes of a tracking report",
     mm_cli_help_plot},
    {"build-demo", mm_cli_cmd_build_demo, "write the demo molecules (idealized geometry) to a folder",
     mm_cli_help_build_demo},
    {NULL, NULL, NULL, NULL}
};

const mm_cli_command *mm_cli_commands(void)
{
    return commands;
}

static void usage(FILE *out)
{
    fprintf(out,
            "usage: molmorph COMMAND [OPTIONS] ...\n"
            "       molmorph help COMMAND | molmorph --help | molmorph --version\n\n"
            "molmorph takes every atom as a sphere, measures the topology of their union\n"
            "(components, tunnels, voids) on its zero alpha-shape, and matches and morphs\n"
            "conformations.\n\ncommands:\n");
    for (const mm_cli_command *c = commands; c->name; c++)
        fprintf(out, "  %-12s %s\n", c->name, c->summary);
    fprintf(out, "\nexit status: 0 success, 1 usage error, 2 bad input, 3 internal error\n");
}

static const mm_cli_command *find(const char *name)
{
    for (const mm_cli_command *c = commands; c->name; c++)
        if (strcmp(c->name, name) == 0)
            return c;
    return NULL;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        exit(MM_CLI_EXIT_USAGE);
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h")) {
        usage(stdout);
        exit(MM_CLI_EXIT_OK);
    }
    if (!strcmp(cmd, "--version") || !strcmp(cmd, "-V")) {
        printf("molmorph %s\n", mm_version());
        exit(MM_CLI_EXIT_OK);
    }
    if (!strcmp(cmd, "help")) {
        const mm_cli_command *c = argc > 2 ? find(argv[2]) : NULL;
        if (argc > 2 && !c) {
            fprintf(stderr, "molmorph: no command '%s'\n", argv[2]);
            exit(MM_CLI_EXIT_USAGE);
        }
        if (c)
            c->help(stdout);
        else
            usage(stdout);
        exit(MM_CLI_EXIT_OK);
    }
    const mm_cli_command *c = find(cmd);
    if (!c) {
        fprintf(stderr, "molmorph: no command '%s' (see 'molmorph --help')\n", cmd);
        exit(MM_CLI_EXIT_USAGE);
    }
    /* Outputs are renamed into place only once the command has succeeded
     * (all of them, one right after the other). */
    mm_cli_init();
    exit(mm_cli_outputs_finish(cmd, c->run(argc - 1, argv + 1)));
}
