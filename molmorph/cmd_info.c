/* molmorph info: what a structure file holds and what the atom policy
 * keeps of it, as a table or as JSON. */
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/elements.h"
#include "core/alloc.h"
#include "formats/report.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"

void mm_cli_help_info(FILE *out)
{
    fprintf(out,
            "usage: molmorph info FILE [OPTIONS]\n\n"
            "Prints the models, chains, residues, atoms by element, the ligands, and what\n"
            "the atom policy keeps and drops (for the model chosen with --model).\n\n"
            "options:\n"
            "  --json             one JSON object instead of the table\n" MM_CLI_INPUT_HELP
            "\nexample:\n  molmorph info 1ATP.pdb --json\n");
}

/* A residue starts where chain, number, icode or name changes. */
static int new_residue(const mm_atom *prev, const mm_atom *a)
{
    return !prev || strcmp(prev->chain, a->chain) || prev->resseq != a->resseq
        || prev->icode != a->icode || strcmp(prev->resname, a->resname);
}

/* Chains are found by their raw identifiers (the JSON holds the UTF-8-safe
 * form), trying the previous atom's chain first: atoms come chain by chain,
 * so the search over all chains runs once per chain change, not per atom. */
static json_t *chains_json(const mm_mol *m, const mm_model *md)
{
    json_t *chains = json_array();
    const char **ids = mm_calloc_array(md->count, sizeof *ids);
    size_t nids = 0, last = 0;
    if (!ids)
        return chains;
    for (size_t i = 0; i < md->count; i++) {
        const mm_atom *a = &m->atoms[md->first + i];
        const mm_atom *prev = i ? a - 1 : NULL;
        size_t k = nids && !strcmp(ids[last], a->chain) ? last : nids;
        for (size_t j = 0; k == nids && j < nids; j++)
            if (!strcmp(ids[j], a->chain))
                k = j;
        if (k == nids) {
            ids[nids++] = a->chain;
            json_array_append_new(chains, json_pack("{s:o,s:i,s:i}", "id",
                                                    mm_report_text(a->chain), "residues", 0,
                                                    "atoms", 0));
        }
        last = k;
        json_t *c = json_array_get(chains, k);
        json_object_set_new(c, "atoms", json_integer(json_integer_value(json_object_get(c, "atoms")) + 1));
        if (new_residue(prev, a))
            json_object_set_new(c, "residues",
                                json_integer(json_integer_value(json_object_get(c, "residues")) + 1));
    }
    free(ids);
    return chains;
}

static json_t *elements_json(const mm_mol *m, const mm_model *md)
{
    size_t count[128] = {0};
    json_t *el = json_object();
    for (size_t i = 0; i < md->count; i++) {
        int z = mm_element_number(m->atoms[md->first + i].element);
        count[z < 128 ? z : 0]++;
    }
    /* Hill order: C, H, then the rest alphabetically. */
    if (count[6])
        json_object_set_new(el, "C", json_integer((int)count[6]));
    if (count[1])
        json_object_set_new(el, "H", json_integer((int)count[1]));
    for (char c1 = 'A'; c1 <= 'Z'; c1++)
        for (int z = 0; z < 128; z++) {
            const char *s = mm_element_symbol(z);
            if (count[z] && s[0] == c1 && z != 6 && z != 1)
                json_object_set_new(el, s, json_integer((int)count[z]));
        }
    return el;
}

static json_t *ligands_json(const mm_mol *m, const mm_model *md)
{
    json_t *lig = json_array();
    json_t *cur = NULL;
    for (size_t i = 0; i < md->count; i++) {
        const mm_atom *a = &m->atoms[md->first + i];
        if (!a->hetatm || mm_mol_is_water(a->resname) || mm_mol_is_polymer_residue(a->resname)) {
            cur = NULL;
            continue;
        }
        if (!cur || new_residue(a - 1, a)) {
            cur = json_pack("{s:o,s:o,s:i,s:i}", "resname", mm_report_text(a->resname),
                            "chain", mm_report_text(a->chain),
                            "resseq", a->resseq, "atoms", 0);
            json_array_append_new(lig, cur);
        }
        json_object_set_new(cur, "atoms", json_integer(json_integer_value(json_object_get(cur, "atoms")) + 1));
    }
    return lig;
}

static json_t *info_json(const char *path, const mm_mol *m, const mm_cli_input_opts *in,
                         const mm_selection *sel)
{
    const mm_model *md = &m->models[in->policy.model - 1];
    size_t residues = 0;
    for (size_t i = 0; i < md->count; i++)
        residues += new_residue(i ? &m->atoms[md->first + i - 1] : NULL, &m->atoms[md->first + i]);
    json_t *models = json_array();
    for (size_t k = 0; k < m->nmodels; k++)
        json_array_append_new(models, json_pack("{s:i,s:i}", "number", m->models[k].number,
                                                "atoms", (int)m->models[k].count));
    json_t *o = json_pack("{s:o,s:s,s:o,s:i,s:i,s:i}", "file", mm_report_text(path), "format", m->format,
                          "models", models, "model", in->policy.model,
                          "atoms", (int)md->count, "residues", (int)residues);
    json_object_set_new(o, "chains", chains_json(m, md));
    json_object_set_new(o, "elements", elements_json(m, md));
    json_object_set_new(o, "ligands", ligands_json(m, md));
    json_object_set_new(o, "policy", json_pack("{s:i,s:i,s:i,s:i,s:i,s:i}",
        "kept", (int)sel->n, "dropped_water", (int)sel->dropped_water,
        "dropped_hydrogens", (int)sel->dropped_hydrogens,
        "dropped_altloc", (int)sel->dropped_altloc,
        "dropped_chain", (int)sel->dropped_chain,
        "dropped_select", (int)sel->dropped_select));
    if (m->has_cell)
        json_object_set_new(o, "cell", json_pack("[f,f,f,f,f,f]", m->cell[0], m->cell[1],
                            m->cell[2], m->cell[3], m->cell[4], m->cell[5]));
    json_object_set_new(o, "conect_bonds", json_integer((int)m->nconect));
    return o;
}

static void print_table(const json_t *o)
{
    const char *key;
    json_t *v;
    size_t i;
    printf("file      %s (%s)\n", json_string_value(json_object_get(o, "file")),
           json_string_value(json_object_get(o, "format")));
    printf("models    %zu (showing model %d)\n", json_array_size(json_object_get(o, "models")),
           (int)json_integer_value(json_object_get(o, "model")));
    printf("atoms     %d in %d residues\n", (int)json_integer_value(json_object_get(o, "atoms")),
           (int)json_integer_value(json_object_get(o, "residues")));
    printf("chains   ");
    json_array_foreach(json_object_get(o, "chains"), i, v)
        printf(" %s:%d res/%d atoms", json_string_value(json_object_get(v, "id"))[0]
               ? json_string_value(json_object_get(v, "id")) : "-",
               (int)json_integer_value(json_object_get(v, "residues")),
               (int)json_integer_value(json_object_get(v, "atoms")));
    printf("\nelements ");
    json_object_foreach(json_object_get(o, "elements"), key, v)
        printf(" %s %d", key, (int)json_integer_value(v));
    printf("\nligands  ");
    if (json_array_size(json_object_get(o, "ligands")) == 0)
        printf(" none");
    json_array_foreach(json_object_get(o, "ligands"), i, v)
        printf(" %s %s%d (%d atoms)", json_string_value(json_object_get(v, "resname")),
               json_string_value(json_object_get(v, "chain")),
               (int)json_integer_value(json_object_get(v, "resseq")),
               (int)json_integer_value(json_object_get(v, "atoms")));
    json_t *p = json_object_get(o, "policy");
    printf("\npolicy    kept %d; dropped %d water, %d hydrogens, %d altloc, %d other-chain, "
           "%d unselected\n",
           (int)json_integer_value(json_object_get(p, "kept")),
           (int)json_integer_value(json_object_get(p, "dropped_water")),
           (int)json_integer_value(json_object_get(p, "dropped_hydrogens")),
           (int)json_integer_value(json_object_get(p, "dropped_altloc")),
           (int)json_integer_value(json_object_get(p, "dropped_chain")),
           (int)json_integer_value(json_object_get(p, "dropped_select")));
}

int mm_cli_cmd_info(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"json", no_argument, NULL, 'j'}, MM_CLI_INPUT_LONGOPTS, {NULL, 0, NULL, 0}};
    mm_cli_input_opts in;
    int opt, r, as_json = 0;
    mm_cli_input_opts_default(&in);
    optind = 1;
    while ((opt = getopt_long(argc, argv, "qh", longopts, NULL)) != -1) {
        if (opt == 'h')
            return mm_cli_help_info(stdout), MM_CLI_EXIT_OK;
        if (opt == 'j')
            as_json = 1;
        else if ((r = mm_cli_input_option("info", opt, optarg, &in)) <= 0)
            return r < 0 ? MM_CLI_EXIT_USAGE : mm_cli_usage("info", "unknown option");
    }
    if (optind != argc - 1)
        return mm_cli_usage("info", "needs exactly one input FILE");
    mm_mol *mol;
    mm_selection *sel;
    /* info reports what the policy keeps, and keeping nothing is a report
     * (kept 0); the commands that need atoms still refuse. */
    in.policy.allow_empty = 1;
    if ((r = mm_cli_load("info", argv[optind], &in, &mol, &sel, NULL)))
        return r;
    json_t *o = info_json(argv[optind], mol, &in, sel);
    if (as_json) {
        char *s = json_dumps(o, JSON_INDENT(2) | JSON_PRESERVE_ORDER);
        if (s)
            puts(s);
        free(s);
    } else {
        print_table(o);
    }
    json_decref(o);
    mm_selection_free(sel);
    mm_mol_free(mol);
    return MM_CLI_EXIT_OK;
}
