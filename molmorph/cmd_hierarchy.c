/* molmorph hierarchy: the levels of the sphere hierarchy with their sphere
 * counts and topological signatures; optionally one level's spheres. */
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/hierarchy.h"
#include "formats/report.h"
#include "formats/xyz.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"

void mm_cli_help_hierarchy(FILE *out)
{
    fprintf(out,
            "usage: molmorph hierarchy FILE [OPTIONS] [--json] [--level K -o OUT.xyzr]\n\n"
            "Builds the hierarchy of spheres (level 0 = the atoms; each level merges\n"
            "neighbours along the zero alpha-shape; the last level is one root sphere) and\n"
            "prints per level: sphere count, mean and largest radius, and how many spheres\n"
            "enclose a tunnel (beta1 > 0) or a void (beta2 > 0) in their subtree.\n"
            "Signatures are computed top-down and not below a sphere with none.\n\n"
            "options:\n"
            "  --json             JSON: levels, and every node's signature\n"
            "  --level K          with -o: write level K's spheres as x y z r\n"
            "  -o, --output OUT   where --level's spheres go ('-' = stdout)\n" MM_CLI_INPUT_HELP
            "\nexample:\n  molmorph hierarchy adk.pdb --level 4 -o adk_l4.xyzr\n");
}

static json_t *level_json(const mm_hierarchy *h, size_t k)
{
    size_t holes = 0, voids = 0;
    double rmax = 0, rsum = 0;
    json_t *sig = json_array();
    for (size_t i = 0; i < h->count[k]; i++) {
        const mm_hnode *n = &h->level[k][i];
        holes += n->beta1 > 0;
        voids += n->beta2 > 0;
        rsum += n->r;
        rmax = n->r > rmax ? n->r : rmax;
        if (n->beta1 || n->beta2)
            json_array_append_new(sig, json_pack("{s:i,s:i,s:i,s:i}", "node", (int)i, "beta1",
                                                 (int)n->beta1, "beta2", (int)n->beta2, "atoms",
                                                 (int)n->leaf_count));
    }
    return json_pack("{s:i,s:i,s:f,s:f,s:i,s:i,s:o}", "level", (int)k, "spheres",
                     (int)h->count[k], "mean_radius", rsum / (double)h->count[k],
                     "max_radius", rmax, "with_tunnels", (int)holes, "with_voids", (int)voids,
                     "signatures", sig);
}

static void print_table(const mm_hierarchy *h, const char *path)
{
    const mm_hnode *root = &h->level[h->nlevels - 1][0];
    printf("%s: %zu levels, root radius %.2f Å, root signature beta1 %ld beta2 %ld\n", path,
           h->nlevels, root->r, root->beta1, root->beta2);
    printf("level  spheres  mean r  max r  tunnels  voids\n");
    for (size_t k = 0; k < h->nlevels; k++) {
        json_t *l = level_json(h, k);
        printf("%5zu  %7d  %6.2f  %5.2f  %7d  %5d\n", k,
               (int)json_integer_value(json_object_get(l, "spheres")),
               json_real_value(json_object_get(l, "mean_radius")),
               json_real_value(json_object_get(l, "max_radius")),
               (int)json_integer_value(json_object_get(l, "with_tunnels")),
               (int)json_integer_value(json_object_get(l, "with_voids")));
        json_decref(l);
    }
}

static int write_level(const mm_hierarchy *h, int level, const char *outpath, mm_err *err)
{
    mm_spheres *s;
    mm_cli_out out;
    int rc = mm_hierarchy_level_spheres(h, (size_t)level, &s, err);
    if (rc)
        return rc;
    if (!(rc = mm_cli_out_open(outpath, &out, err))) {
        rc = mm_xyzr_write(out.f, s, err);
        rc = mm_cli_out_done(&out, rc, err);
    }
    mm_spheres_free(s);
    return rc;
}

static void print_json(const mm_hierarchy *h, const char *path, size_t atoms)
{
    json_t *levels = json_array();
    for (size_t k = 0; k < h->nlevels; k++)
        json_array_append_new(levels, level_json(h, k));
    const mm_hnode *root = &h->level[h->nlevels - 1][0];
    json_t *o = json_pack("{s:o,s:i,s:i,s:[i,i],s:i,s:o}", "file", mm_report_text(path), "atoms", (int)atoms,
                          "levels_count", (int)h->nlevels, "root_signature", (int)root->beta1,
                          (int)root->beta2, "signatures_computed", (int)h->n_signatures,
                          "levels", levels);
    char *s = json_dumps(o, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(6));
    if (s)
        puts(s);
    free(s);
    json_decref(o);
}

int mm_cli_cmd_hierarchy(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"json", no_argument, NULL, 'j'}, {"level", required_argument, NULL, 'L'},
        {"output", required_argument, NULL, 'o'}, MM_CLI_INPUT_LONGOPTS, {NULL, 0, NULL, 0}};
    mm_cli_input_opts in;
    int opt, r, as_json = 0, level = -1;
    const char *outpath = NULL;
    mm_cli_input_opts_default(&in);
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (opt == 'h')
            return mm_cli_help_hierarchy(stdout), MM_CLI_EXIT_OK;
        if (opt == 'j')
            as_json = 1;
        else if (opt == 'o')
            outpath = optarg;
        else if (opt == 'L') {
            if (mm_cli_int(optarg, 0, 1000, &level))
                return mm_cli_usage("hierarchy", "--level needs a level number from 0");
        } else if ((r = mm_cli_input_option("hierarchy", opt, optarg, &in)) <= 0)
            return r < 0 ? MM_CLI_EXIT_USAGE : mm_cli_usage("hierarchy", "unknown option");
    }
    if (optind != argc - 1)
        return mm_cli_usage("hierarchy", "needs exactly one input FILE");
    if ((level >= 0) != (outpath != NULL))
        return mm_cli_usage("hierarchy", "--level and -o go together");
    const mm_write_format *of;
    if (mm_cli_out_format("hierarchy", "-o", outpath, MM_WRITE_BIT(MM_WRITE_XYZR), MM_WRITE_XYZR, &of))
        return MM_CLI_EXIT_USAGE;
    mm_mol *mol;
    mm_spheres *sph;
    mm_hierarchy *h = NULL;
    mm_err err;
    if ((r = mm_cli_load("hierarchy", argv[optind], &in, &mol, NULL, &sph)))
        return r;
    int rc = mm_hierarchy_build(sph, &h, &err);
    if (!rc)
        rc = mm_hierarchy_signatures(h, &err);
    if (!rc && level >= 0)
        rc = write_level(h, level, outpath, &err);
    if (!rc && as_json)
        print_json(h, argv[optind], sph->n);
    else if (!rc && level < 0)
        print_table(h, argv[optind]);
    mm_hierarchy_free(h);
    mm_spheres_free(sph);
    mm_mol_free(mol);
    return rc ? mm_cli_fail("hierarchy", &err) : MM_CLI_EXIT_OK;
}
