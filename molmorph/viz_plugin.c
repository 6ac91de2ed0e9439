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
#include <sys/resource.h>
#include <unistd.h>

#include "molmorph/cli.h"
#include "molmorph/commands.h"
#include "molmorph/viz_commands.h"

/* Software OpenGL (Mesa's llvmpipe) under VTK needs about 1.1 GiB of
 * address space for an 800x600 render on two cores, more with more cores.
 * Below this, loading VTK, creating the GL context or starting llvmpipe's
 * threads fails in ways that end in abort() or SIGSEGV deep inside Mesa, so
 * a lower `ulimit -v` is refused before anything is loaded. */
#define MIN_ADDRESS_SPACE_MIB 2048

/* 0 when the address-space limit leaves room to render; else MM_EINVAL
 * with the reason in err. */
static int address_space_check(mm_err *err)
{
    struct rlimit rl;
    if (getrlimit(RLIMIT_AS, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY ||
        rl.rlim_cur >= (rlim_t)MIN_ADDRESS_SPACE_MIB << 20)
        return MM_OK;
    return mm_err_set(err, MM_EINVAL, "the address-space limit (ulimit -v) is %llu MiB; "
                      "rendering with OpenGL needs at least %d MiB",
                      (unsigned long long)(rl.rlim_cur >> 20), MIN_ADDRESS_SPACE_MIB);
}

/* 1 when the address-space limit leaves room to render; else prints why. */
static int address_space_ok(const char *cmd)
{
    mm_err err;
    mm_err_clear(&err);
    if (address_space_check(&err) == MM_OK)
        return 1;
    fprintf(stderr, "molmorph %s: %s\n", cmd, err.msg);
    return 0;
}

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

/* Loads the plugin (dlopen keeps one copy per process however often it is
 * called); NULL with a message in why. */
static const mm_cli_viz_table *load(char *why, size_t size)
{
    char path[PATH_MAX];
    plugin_path(path);
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        snprintf(why, size, "cannot load the rendering plugin %s: %s", path, dlerror());
        return NULL;
    }
    const mm_cli_viz_table *(*entry)(void) = (const mm_cli_viz_table *(*)(void))dlsym(h, "mm_viz_plugin");
    const mm_cli_viz_table *t = entry ? entry() : NULL;
    if (!t || t->abi != MM_CLI_VIZ_ABI) {
        snprintf(why, size, "%s is not a molmorph %d rendering plugin", path, MM_CLI_VIZ_ABI);
        return NULL;
    }
    return t;
}

/* The plugin, or NULL with a message printed. */
static const mm_cli_viz_table *plugin(const char *cmd)
{
    char why[PATH_MAX + 256];
    const mm_cli_viz_table *t = load(why, sizeof why);
    if (!t)
        fprintf(stderr, "molmorph %s: %s\n", cmd, why);
    return t;
}

int mm_cli_plot_report(const json_t *report, const char *name, const char *outpath,
                       const mm_cli_viz_plot_opts *o, mm_err *err)
{
    int rc = address_space_check(err);
    if (rc != MM_OK)
        return rc;
    char why[PATH_MAX + 256];
    const mm_cli_viz_table *t = load(why, sizeof why);
    return t ? t->plot_report(report, name, outpath, o, mm_cli_out_hooks(), err)
             : mm_err_set(err, MM_EINTERNAL, "%s", why);
}

int mm_cli_cmd_render(int argc, char **argv)
{
    if (!address_space_ok("render"))
        return MM_CLI_EXIT_INPUT;
    const mm_cli_viz_table *t = plugin("render");
    return t ? t->render(argc, argv, mm_cli_out_hooks()) : MM_CLI_EXIT_INTERNAL;
}

void mm_cli_help_render(FILE *out)
{
    const mm_cli_viz_table *t = plugin("render");
    if (t)
        t->help_render(out);
}

int mm_cli_cmd_view(int argc, char **argv)
{
    if (!address_space_ok("view"))
        return MM_CLI_EXIT_INPUT;
    const mm_cli_viz_table *t = plugin("view");
    return t ? t->view(argc, argv, mm_cli_out_hooks()) : MM_CLI_EXIT_INTERNAL;
}

void mm_cli_help_view(FILE *out)
{
    const mm_cli_viz_table *t = plugin("view");
    if (t)
        t->help_view(out);
}

int mm_cli_cmd_plot(int argc, char **argv)
{
    if (!address_space_ok("plot"))
        return MM_CLI_EXIT_INPUT;
    const mm_cli_viz_table *t = plugin("plot");
    return t ? t->plot(argc, argv, mm_cli_out_hooks()) : MM_CLI_EXIT_INTERNAL;
}

void mm_cli_help_plot(FILE *out)
{
    const mm_cli_viz_table *t = plugin("plot");
    if (t)
        t->help_plot(out);
}
