/* Viewer scripts (PyMOL .pml, ChimeraX .cxc) that open the outputs of
 * morph, voids and track the way they are meant: frames as states, cavity
 * pseudo-atoms as spheres of their radii coloured by track, the protein as
 * a cartoon.  See scene_script.h. */
#include "molmorph/scene_script.h"

#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "molmorph/cli.h"

#ifndef PATH_MAX
#define PATH_MAX 4096
#endif

/* The absolute path of p: its folder resolved (it must exist: the file
 * itself may still be a temporary waiting for its rename) plus its name. */
static int absolute(const char *p, char *out, mm_err *err)
{
    char dir[PATH_MAX], real[PATH_MAX];
    const char *slash = strrchr(p, '/');
    const char *name = slash ? slash + 1 : p;
    size_t n = slash ? (size_t)(slash - p) : 0;
    if (n >= sizeof dir)
        return mm_err_set(err, MM_EINVAL, "%s: path too long", p);
    if (slash && n == 0)
        strcpy(dir, "/");
    else if (slash)
        memcpy(dir, p, n), dir[n] = '\0';
    else
        strcpy(dir, ".");
    if (!realpath(dir, real))
        return mm_err_set(err, MM_EIO, "%s: cannot resolve its folder", p);
    if (snprintf(out, PATH_MAX, "%s%s%s", real, strcmp(real, "/") ? "/" : "", name) >= PATH_MAX)
        return mm_err_set(err, MM_EINVAL, "%s: path too long", p);
    return MM_OK;
}

/* target's path relative to the folder of script (both absolute). */
static int relative(const char *script, const char *target, char *out, mm_err *err)
{
    size_t common = 0, i;
    for (i = 0; script[i] && script[i] == target[i]; i++)
        if (script[i] == '/')
            common = i + 1;
    out[0] = '\0';
    size_t len = 0;
    for (i = common; script[i]; i++)
        if (script[i] == '/') {
            if (len + 3 >= PATH_MAX)
                return mm_err_set(err, MM_EINVAL, "%s: path too long", target);
            memcpy(out + len, "../", 4);
            len += 3;
        }
    if (len + strlen(target + common) >= PATH_MAX)
        return mm_err_set(err, MM_EINVAL, "%s: path too long", target);
    strcpy(out + len, target + common);
    return MM_OK;
}

/* The path of file as the script names it: relative to the script, and
 * free of the characters on which the viewers split their commands. */
static int script_path(const char *script, const char *file, char *out, mm_err *err)
{
    char s[PATH_MAX], f[PATH_MAX];
    for (const char *c = file; *c; c++)
        if ((unsigned char)*c < 0x20 || strchr(" ,;#\"'\\", *c))
            return mm_err_set(err, MM_EINVAL, "%s: a viewer script cannot name a path with "
                              "spaces or any of , ; # \" ' \\ (rename it)", file);
    int rc = absolute(script, s, err);
    if (!rc)
        rc = absolute(file, f, err);
    return rc ? rc : relative(s, f, out, err);
}

/* PyMOL resolves paths against its working folder, so the script first
 * moves to its own folder (pymol.__script__ is the script being run). */
static void pymol_chdir(FILE *f)
{
    fputs("python\n"
          "import os, pymol\n"
          "if os.path.isfile(str(getattr(pymol, '__script__', ''))):\n"
          "    cmd.cd(os.path.dirname(os.path.abspath(pymol.__script__)))\n"
          "python end\n", f);
}

static void write_pymol(FILE *f, const mm_scene *s, const char *st, const char *tr,
                        const char *cv)
{
    const char *prot = s->cavities_inside ? "protein and not resn VOI" : "protein";
    const char *cav = s->cavities_inside ? "protein and resn VOI" : "cavities";
    fprintf(f, "# molmorph scene for PyMOL (pymol FILE.pml, or @FILE.pml): %s\n"
               "# Paths are relative to this script: move it together with its files.\n",
            s->what);
    pymol_chdir(f);
    if (st)
        fprintf(f, "load %s, protein\n", st);
    if (tr)
        fprintf(f, "load_traj %s, protein, state=1\n", tr);
    /* discrete: every frame keeps its own pseudo-atoms, so the radius and
     * occupancy of a track can differ from state to state */
    if (cv && !s->cavities_inside)
        fprintf(f, "load %s, cavities, discrete=1\n", cv);
    fputs("hide everything\n", f);
    if (st)
        /* see-through, since the cavities lie inside */
        fprintf(f, "show cartoon, %s\ncolor grey80, %s\nset cartoon_transparency, 0.4\n", prot,
                prot);
    if (cv || s->cavities_inside)
        fprintf(f, "alter %s, vdw=b\nrebuild\nshow spheres, %s and q>0\n"
                   "spectrum resi, rainbow, %s\n", cav, cav, cav);
    fprintf(f, "set all_states, 0\nframe 1\norient %s\n", st ? "protein" : "cavities");
}

static void write_chimerax(FILE *f, const mm_scene *s, const char *st, const char *tr,
                           const char *cv)
{
    const char *prot = s->cavities_inside ? "#1&~:VOI" : "#1";
    const char *cav = s->cavities_inside ? "#1:VOI" : st ? "#2" : "#1";
    fprintf(f, "# molmorph scene for ChimeraX (open FILE.cxc): %s\n"
               "# Paths are relative to this script: move it together with its files.\n",
            s->what);
    if (st)
        fprintf(f, "open %s%s\n", st, s->cavities_inside || tr ? "" : " coordsets true");
    if (tr)
        fprintf(f, "open %s structureModel #1\n", tr);
    if (cv && !s->cavities_inside)
        fprintf(f, "open %s coordsets true\n", cv);
    fputs("hide atoms\n", f);
    if (st)
        fprintf(f, "cartoon %s\ncolor %s lightgray\ntransparency %s 40 target c\n", prot, prot,
                prot);
    if (cv || s->cavities_inside)
        fprintf(f, "style %s sphere\nsize byattribute bfactor %s 0,0 100,100\n"
                   "color byattribute r:number %s palette rainbow\nshow %s atoms\n",
                cav, cav, cav, cav);
    fputs("view\n", f);
    if (!s->cavities_inside)
        fprintf(f, "coordset %s%s 1\n", st ? "#1" : "", st && cv ? ",2" : cv ? "#1" : "");
}

int mm_cli_scene_print(FILE *f, mm_scene_viewer v, const mm_scene *s, const char *script,
                   mm_err *err)
{
    char st[PATH_MAX], tr[PATH_MAX], cv[PATH_MAX];
    int rc = MM_OK;
    if (s->structure)
        rc = script_path(script, s->structure, st, err);
    if (!rc && s->trajectory)
        rc = script_path(script, s->trajectory, tr, err);
    if (!rc && s->cavities)
        rc = script_path(script, s->cavities, cv, err);
    if (rc)
        return rc;
    if (v == MM_SCENE_PYMOL)
        write_pymol(f, s, s->structure ? st : NULL, s->trajectory ? tr : NULL,
                    s->cavities ? cv : NULL);
    else
        write_chimerax(f, s, s->structure ? st : NULL, s->trajectory ? tr : NULL,
                       s->cavities ? cv : NULL);
    return MM_OK;
}

int mm_cli_scene_write(const char *path, mm_scene_viewer v, const mm_scene *s, mm_err *err)
{
    mm_cli_out out;
    memset(&out, 0, sizeof out);
    int rc = mm_cli_out_open(path, &out, err);
    if (rc)
        return rc;
    rc = mm_cli_scene_print(out.f, v, s, path, err);
    return mm_cli_out_done(&out, rc, err);
}

int mm_cli_scene_check(const char *cmd, const char *pymol, const char *chimerax)
{
    if ((pymol && !strcmp(pymol, "-")) || (chimerax && !strcmp(chimerax, "-")))
        return mm_cli_usage(cmd, "--pymol and --chimerax write a script file, not stdout");
    return 0;
}
