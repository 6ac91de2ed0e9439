/* molmorph info: what a structure file holds and what the atom policy
 * keeps of it, as a table or as JSON. */
#include <jansson.h>
#include <stdint.h>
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
            "the atom policy keeps and drops (for the model chosen with --model).  On a\n"
            "trajectory (DCD, XTC, TRR) it prints its format, frames, atoms, box and clock (time\n"
            "step, first time); with --top also the topology's atoms at frame 1 (or\n"
            "--frame K).\n\n"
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

/* A chain id (up to 4 bytes, NUL-padded) as one number, for hashing. */
static uint32_t chain_key(const char *id)
{
    unsigned char b[4] = {0, 0, 0, 0};
    for (size_t k = 0; k < 4 && id[k]; k++)
        b[k] = (unsigned char)id[k];
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

typedef struct chain_count {
    const char *id;
    size_t atoms, residues;
} chain_count;

/* Index of chain id in the open-addressing table slot[cap] (cap a power of
 * two above the number of chains; -1 = empty), adding it to c[] when new:
 * constant time per atom, so counting is linear in atoms whatever the
 * order of the chains (waters of each chain after all the chains, say). */
static size_t chain_index(const char *id, long *slot, size_t cap, chain_count *c, size_t *nc)
{
    size_t h = (size_t)(chain_key(id) * 2654435761u) & (cap - 1);
    while (slot[h] >= 0 && strcmp(c[slot[h]].id, id))
        h = (h + 1) & (cap - 1);
    if (slot[h] < 0) {
        c[*nc].id = id;
        c[*nc].atoms = c[*nc].residues = 0;
        slot[h] = (long)(*nc)++;
    }
    return (size_t)slot[h];
}

/* Chains in order of first appearance, with their atoms and residues. */
static json_t *chains_json(const mm_mol *m, const mm_model *md)
{
    json_t *chains = json_array();
    size_t cap = 16, nc = 0;
    while (cap < 2 * md->count)
        cap *= 2;
    chain_count *c = mm_calloc_array(md->count ? md->count : 1, sizeof *c);
    long *slot = mm_alloc_array(cap, sizeof *slot);
    if (!c || !slot) {
        free(c);
        free(slot);
        return chains;
    }
    for (size_t h = 0; h < cap; h++)
        slot[h] = -1;
    for (size_t i = 0; i < md->count; i++) {
        const mm_atom *a = &m->atoms[md->first + i];
        size_t k = chain_index(a->chain, slot, cap, c, &nc);
        c[k].atoms++;
        c[k].residues += new_residue(i ? a - 1 : NULL, a);
    }
    for (size_t k = 0; k < nc; k++)
        json_array_append_new(chains, json_pack("{s:o,s:I,s:I}", "id", mm_report_text(c[k].id),
                                                "residues", (json_int_t)c[k].residues, "atoms",
                                                (json_int_t)c[k].atoms));
    free(c);
    free(slot);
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

/* A trajectory's facts; "box" is null when the file has none. */
static json_t *trajectory_json(const mm_source_summary *t)
{
    json_t *o = json_pack("{s:s,s:i,s:i}", "format", t->format, "frames", (int)t->frames,
                          "atoms", (int)t->atoms);
    json_object_set_new(o, "box", t->has_cell ? json_pack("[f,f,f,f,f,f]", t->cell[0],
                        t->cell[1], t->cell[2], t->cell[3], t->cell[4], t->cell[5])
                                              : json_null());
    json_object_set_new(o, "time_step_ps", t->has_time && t->dt_ps > 0 ? json_real(t->dt_ps)
                                                                      : json_null());
    json_object_set_new(o, "first_time_ps", t->has_time ? json_real(t->first_time_ps)
                                                        : json_null());
    json_object_set_new(o, "first_step", t->first_step >= 0 ? json_integer(t->first_step)
                                                            : json_null());
    json_object_set_new(o, "step_interval", t->step_interval > 0
                                                ? json_integer(t->step_interval) : json_null());
    return o;
}

static void print_trajectory(const json_t *t)
{
    json_t *box = json_object_get(t, "box");
    printf("trajectory %s, %d frames of %d atoms\n", json_string_value(json_object_get(t, "format")),
           (int)json_integer_value(json_object_get(t, "frames")),
           (int)json_integer_value(json_object_get(t, "atoms")));
    if (json_is_array(box))
        printf("box       %.3f %.3f %.3f Å, %.2f %.2f %.2f° (frame 1)\n",
               json_real_value(json_array_get(box, 0)), json_real_value(json_array_get(box, 1)),
               json_real_value(json_array_get(box, 2)), json_real_value(json_array_get(box, 3)),
               json_real_value(json_array_get(box, 4)), json_real_value(json_array_get(box, 5)));
    else
        printf("box       none\n");
    if (json_is_real(json_object_get(t, "first_time_ps")))
        printf("time      from %g ps", json_real_value(json_object_get(t, "first_time_ps")));
    else
        printf("time      not recorded");
    if (json_is_real(json_object_get(t, "time_step_ps")))
        printf(", %g ps between frames", json_real_value(json_object_get(t, "time_step_ps")));
    if (json_is_integer(json_object_get(t, "step_interval")))
        printf(" (%d MD steps)", (int)json_integer_value(json_object_get(t, "step_interval")));
    printf("\n");
}

static void print_table(const json_t *o)
{
    if (!json_object_get(o, "file")) {
        print_trajectory(json_object_get(o, "trajectory"));
        return;
    }
    if (json_object_get(o, "trajectory"))
        print_trajectory(json_object_get(o, "trajectory"));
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

/* The trajectory section of a DCD, XTC or TRR, read alone or with its --top. */
static int trajectory_facts(const char *path, const mm_cli_input_opts *in, json_t **out)
{
    mm_source_summary t;
    mm_source *src = NULL;
    mm_err err;
    mm_err_clear(&err);
    int rc = in->top ? mm_cli_source_open("info", &path, 1, in, &src, &err)
                     : mm_source_trajectory_info(path, &t, &err);
    if (!rc && src)
        rc = mm_source_info(src, &t);
    mm_source_free(src);
    if (rc)
        return mm_cli_fail("info", &err);
    *out = trajectory_json(&t);
    return MM_CLI_EXIT_OK;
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
    const char *path = argv[optind];
    json_t *traj = NULL, *o;
    if (mm_source_is_trajectory(path) && (r = trajectory_facts(path, &in, &traj)))
        return r;
    if (traj && !in.top) {
        o = json_pack("{s:o}", "trajectory", traj);
    } else {
        mm_mol *mol;
        mm_selection *sel;
        /* info reports what the policy keeps, and keeping nothing is a
         * report (kept 0); the commands that need atoms still refuse. */
        in.policy.allow_empty = 1;
        /* Nothing info prints depends on coordinates unless a selection
         * measures distances ("within"), so the molecules are not made
         * whole in the box: that inferred every bond and was 90% of the
         * CPU of info on a 390,000-atom mmCIF with a cell. */
        if (!in.select)
            in.no_unwrap = 1;
        if ((r = mm_cli_load("info", path, &in, &mol, &sel, NULL))) {
            json_decref(traj);
            return r;
        }
        o = info_json(path, mol, &in, sel);
        if (traj)
            json_object_set_new(o, "trajectory", traj);
        mm_selection_free(sel);
        mm_mol_free(mol);
    }
    if (as_json) {
        char *s = json_dumps(o, JSON_INDENT(2) | JSON_PRESERVE_ORDER);
        if (s)
            puts(s);
        free(s);
    } else {
        print_table(o);
    }
    json_decref(o);
    return MM_CLI_EXIT_OK;
}
