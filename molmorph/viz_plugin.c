/* The render, view and plot commands as the executable sees them: each
 * loads the rendering plugin on first use and calls into it.  The plugin is
 * $MOLMORPH_VIZ_PLUGIN when set, else molmorph-viz.so beside the executable
 * (the build tree), else MM_VIZ_PLUGIN_REL/molmorph-viz.so relative to the
 * executable's folder (the installed tree: ../lib/molmorph by default; the
 * Makefile defines it from bindir and pkglibdir). */
#include <dlfcn.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "molmorph/cli.h"
#include "molmorph/commands.h"
#include "molmorph/viz_commands.h"

#ifndef MM_VIZ_PLUGIN_REL
#define MM_VIZ_PLUGIN_REL "../lib/molmorph"
#endif

/* Writes the plugin's path into path (PATH_MAX bytes). */
static void plugin_path(char *path)
{
    const char *env = getenv("MOLMORPH_VIZ_PLUGIN");
    if (env && *env) {
        snprintf(path, PATH_MAX, "%s", env);
        return;
    }
    char dir[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", dir, sizeof dir - 1);
    if (n <= 0)
        n = 0;
    dir[n] = '\0';
    char *slash = strrchr(dir, '/');
    if (slash)
        *slash = '\0';
    else
        snprintf(dir, sizeof dir, ".");
    /* A path too long for PATH_MAX would name no file: dlopen reports it. */
    int k = snprintf(path, PATH_MAX, "%s/molmorph-viz.so", dir);
    if (k > 0 && k < PATH_MAX && access(path, F_OK) == 0)
        return;
    k = snprintf(path, PATH_MAX, "%s/%s/molmorph-viz.so", dir, MM_VIZ_PLUGIN_REL);
    if (k < 0 || k >= PATH_MAX)
        path[0] = '\0';
}

/* Loads the plugin once per process; NULL with a message printed. */
static const mm_viz_table *plugin(const char *cmd)
{
    char path[PATH_MAX];
    plugin_path(path);
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        fprintf(stderr, "molmorph %s: cannot load the rendering plugin %s: %s\n", cmd, path,
                dlerror());
        return NULL;
    }
    const mm_viz_table *(*entry)(void) = (const mm_viz_table *(*)(void))dlsym(h, "mm_viz_plugin");
    const mm_viz_table *t = entry ? entry() : NULL;
    if (!t || t->abi != MM_VIZ_ABI) {
        fprintf(stderr, "molmorph %s: %s is not a molmorph %d rendering plugin\n", cmd, path,
                MM_VIZ_ABI);
        return NULL;
    }
    return t;
}

int mm_cmd_render(int argc, char **argv)
{
    const mm_viz_table *t = plugin("render");
    return t ? t->render(argc, argv) : MM_EXIT_INTERNAL;
}

void mm_help_render(FILE *out)
{
    const mm_viz_table *t = plugin("render");
    if (t)
        t->help_render(out);
}

int mm_cmd_view(int argc, char **argv)
{
    const mm_viz_table *t = plugin("view");
    return t ? t->view(argc, argv) : MM_EXIT_INTERNAL;
}

void mm_help_view(FILE *out)
{
    const mm_viz_table *t = plugin("view");
    if (t)
        t->help_view(out);
}

int mm_cmd_plot(int argc, char **argv)
{
    const mm_viz_table *t = plugin("plot");
    return t ? t->plot(argc, argv) : MM_EXIT_INTERNAL;
}

void mm_help_plot(FILE *out)
{
    const mm_viz_table *t = plugin("plot");
    if (t)
        t->help_plot(out);
}
