/* molmorph cavities: the enclosed voids, the open pockets and the tunnels
 * of the union of atom spheres at a probe radius, each with its lifetime in
 * the weighted alpha filtration, as a table and as JSON. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/alpha.h"
#include "core/persist.h"
#include "core/msvol.h"
#include "core/pockets.h"
#include "core/topology.h"
#include "core/tunnels.h"
#include "core/voids.h"
#include "formats/report.h"
#include "formats/report_tunnels.h"
#include "molmorph/cli.h"
#include "molmorph/commands.h"

void mm_cli_help_cavities(FILE *out)
{
    fprintf(out,
            "usage: molmorph cavities FILE [OPTIONS] [--json] [-o OUT]\n\n"
            "Finds the cavities that hold a probe: enclosed voids, open pockets (empty\n"
            "space whose mouths are narrower than its inside, as CASTp) and tunnels, and\n"
            "ranks them by persistence: the probe radius at which a cavity's mouths close\n"
            "and the one at which it fills, from the weighted alpha filtration of the\n"
            "atoms inflated by the probe.  Volumes and areas are given in both models,\n"
            "exact: solvent-accessible (SA, the probe centre's space) and molecular-surface\n"
            "(MS, the space the probe sweeps).  Tunnels are those of `molmorph tunnels`.\n"
            "The default probe here is 1.4 (water).\n\n"
            "options:\n"
            "  --json             JSON instead of the table\n"
            "  -o, --output OUT   write the report to OUT ('-' = stdout): .json or .txt\n"
            "  --min-persistence A  pockets whose inside is at least A Å of probe radius\n"
            "                     wider than their mouths (default 0.2)\n"
            MM_CLI_INPUT_HELP
            "\nexample:\n  molmorph cavities 1ATP.pdb --probe 1.4 --json -o cavities.json\n");
}

/* Everything one run computes. */
typedef struct cav {
    mm_alpha *a;
    mm_topology *t;
    mm_voids *v;
    mm_persist *p;
    mm_pockets *pk;
    size_t *void_pair;     /* per void: its dimension-2 pair or NONE */
    mm_tunnels *tn;        /* the tunnels of the same inflated spheres */
    const size_t *sphere_atom; /* borrowed: the spheres' atoms (mm_spheres) */
} cav;

static void cav_free(cav *c)
{
    mm_tunnels_free(c->tn);
    mm_pockets_free(c->pk);
    mm_persist_free(c->p);
    mm_voids_free(c->v);
    mm_topology_free(c->t);
    mm_alpha_free(c->a);
    free(c->void_pair);
}

/* A void's pair: the one its latest cell kills (the void's piece of the
 * complement keeps its latest cell as it grows, elder rule). */
static void void_pairs(cav *c)
{
    size_t c0 = c->p->n_simplices - c->p->n_cells;
    for (size_t k = 0; k < c->t->n_voids; k++) {
        size_t best = MM_PERSIST_NONE;
        for (size_t i = c->t->void_start[k]; i < c->t->void_start[k + 1]; i++) {
            size_t cell = c->t->void_cells[i];
            if (best == MM_PERSIST_NONE || c->p->rank[c0 + cell] > c->p->rank[c0 + best])
                best = cell;
        }
        c->void_pair[k] = best == MM_PERSIST_NONE ? MM_PERSIST_NONE : c->p->cell_pair[best];
    }
}

/* The molecular-surface volume and area of every pocket: its empty cells
 * dilated by the probe (core/msvol.h; the SA ones at probe 0). */
static int pockets_ms(cav *c, double probe, mm_err *err)
{
    for (size_t k = 0; k < c->pk->n; k++) {
        mm_pocket *pk = &c->pk->pockets[k];
        int rc = mm_msvol_cells(c->a, pk->cells, pk->n_cells, probe, &pk->ms_volume,
                                &pk->ms_area, NULL, err);
        if (rc)
            return rc;
    }
    return MM_OK;
}

/* Voids (both volume models), persistence, pockets and tunnels of the
 * spheres s, whose radii already include the probe po->probe, all on one
 * triangulation (the tunnels' too). */
static int analyze(const mm_spheres *s, const mm_pocket_opts *po, cav *c, mm_err *err)
{
    mm_tunnels_opts to;
    mm_tunnels_opts_default(&to);
    to.probe = po->probe;
    int rc = mm_alpha_create(s->n, s->xyz, s->r, &c->a, err);
    if (!rc)
        rc = mm_topology_compute(c->a, &c->t, err);
    if (!rc)
        rc = mm_voids_compute_probe(c->a, c->t, po->probe, &c->v, err);
    if (!rc)
        rc = mm_persist_compute(c->a, &c->p, err);
    if (!rc)
        rc = mm_pockets_compute(c->a, c->p, po, &c->pk, err);
    if (!rc)
        rc = pockets_ms(c, po->probe, err);
    if (!rc)
        rc = mm_tunnels_find_alpha(s, c->a, c->t, &to, &c->tn, err);
    if (!rc && !(c->void_pair = mm_calloc_array(c->t->n_voids + 1, sizeof *c->void_pair)))
        rc = mm_err_set(err, MM_ENOMEM, "out of memory");
    if (!rc)
        void_pairs(c);
    return rc;
}

static const char *plural(size_t n, const char *one, const char *many)
{
    return n == 1 ? one : many;
}

static void residue_label(const mm_atom *a, char *buf, size_t n)
{
    char ic[2] = {a->icode != ' ' ? a->icode : '\0', '\0'};
    snprintf(buf, n, "%s%s%s %d%s", a->chain, a->chain[0] ? ":" : "", a->resname, a->resseq, ic);
}

/* The distinct residues of the lining spheres, in sphere order, as JSON
 * strings. */
static json_t *residues_json(const mm_mol *m, const size_t *atom, const size_t *l, size_t n)
{
    json_t *arr = json_array();
    char prev[64] = "", buf[64];
    for (size_t i = 0; arr && i < n; i++) {
        residue_label(&m->atoms[atom[l[i]]], buf, sizeof buf);
        if (strcmp(buf, prev) == 0)
            continue;
        int seen = 0;
        for (size_t j = 0; j < json_array_size(arr) && !seen; j++)
            seen = strcmp(json_string_value(json_array_get(arr, j)), buf) == 0;
        if (!seen)
            json_array_append_new(arr, json_string(buf));
        strcpy(prev, buf);
    }
    return arr;
}

static json_t *atoms_json(const mm_mol *m, const mm_selection *sel, const size_t *l, size_t n)
{
    json_t *arr = json_array();
    for (size_t i = 0; arr && i < n; i++)
        json_array_append_new(arr, json_integer(m->atoms[sel->atom[l[i]]].serial));
    return arr;
}

static json_t *jreal(double x)
{
    return isfinite(x) ? json_real(x) : json_null();
}

static json_t *xyz_json(const double *x)
{
    return json_pack("[o,o,o]", jreal(x[0]), jreal(x[1]), jreal(x[2]));
}

/* The probe radii (Å) at which the class of pair k is born and dies. */
static void pair_probes(const cav *c, size_t k, double probe, double *born, double *dies,
                        double *spread)
{
    const mm_persist_pair *pr = &c->p->pairs[k];
    double s1, s2;
    mm_persist_probe(c->p, c->a, pr->birth_simplex, pr->birth, probe, born, &s1);
    mm_persist_probe(c->p, c->a, pr->death_simplex, pr->death, probe, dies, &s2);
    *spread = s1 > s2 ? s1 : s2;
}

static json_t *void_json(const cav *c, size_t k, const mm_mol *m, const mm_selection *sel,
                         double probe)
{
    const mm_void *v = &c->v->voids[k];
    json_t *o = json_pack("{s:I,s:I,s:o,s:o,s:o,s:o,s:o,s:o,s:o}", "id", (json_int_t)k + 1,
                          "cells", (json_int_t)v->n_cells, "sa_volume", jreal(v->volume),
                          "sa_area", jreal(v->area), "ms_volume", jreal(v->ms_volume),
                          "ms_area", jreal(v->ms_area), "clearance",
                          jreal(v->clearance), "centre", xyz_json(v->centre), "lining_atoms",
                          atoms_json(m, sel, v->lining, v->n_lining));
    if (o)
        json_object_set_new(o, "lining_residues", residues_json(m, sel->atom, v->lining, v->n_lining));
    if (o && c->void_pair[k] != MM_PERSIST_NONE) {
        const mm_persist_pair *pr = &c->p->pairs[c->void_pair[k]];
        double b, d, s;
        pair_probes(c, c->void_pair[k], probe, &b, &d, &s);
        json_object_set_new(o, "persistence",
                            json_pack("{s:o,s:o,s:o,s:o,s:o,s:o}", "birth_alpha", jreal(pr->birth),
                                      "death_alpha", jreal(pr->death), "closes_at_probe",
                                      jreal(b), "fills_at_probe", jreal(d), "persistence",
                                      jreal(d - b), "conversion_spread", jreal(s)));
    }
    return o;
}

static json_t *mouths_json(const mm_pocket *pk)
{
    json_t *arr = json_array();
    for (size_t i = 0; arr && i < pk->n_mouths; i++) {
        const mm_pocket_mouth *mo = &pk->mouths[i];
        json_array_append_new(arr, json_pack("{s:I,s:o,s:o,s:o}", "triangles",
                                             (json_int_t)mo->n_triangles, "area", jreal(mo->area),
                                             "radius", jreal(mo->radius), "alpha",
                                             jreal(mo->alpha)));
    }
    return arr;
}

static json_t *pocket_json(const mm_pocket *pk, size_t k, const mm_mol *m,
                           const mm_selection *sel)
{
    json_t *o = json_pack("{s:I,s:o,s:I,s:o,s:o,s:o,s:o,s:o,s:o,s:o}", "rank", (json_int_t)k + 1,
                          "parent", pk->parent == MM_PERSIST_NONE ? json_null()
                                    : json_integer((json_int_t)pk->parent + 1),
                          "cells", (json_int_t)pk->n_cells, "mouths", mouths_json(pk),
                          "mouth_radius", jreal(pk->mouth_radius), "fill_radius",
                          jreal(pk->fill_radius), "persistence", jreal(pk->persistence),
                          "birth_alpha", jreal(pk->birth), "death_alpha", jreal(pk->death),
                          "conversion_spread", jreal(pk->spread));
    if (!o)
        return NULL;
    json_object_set_new(o, "mouth_area", jreal(pk->mouth_area));
    json_object_set_new(o, "narrowest_mouth_radius", jreal(pk->narrowest_mouth));
    json_object_set_new(o, "sa_volume", jreal(pk->sa_volume));
    json_object_set_new(o, "sa_area", jreal(pk->sa_area));
    json_object_set_new(o, "ms_volume", jreal(pk->ms_volume));
    json_object_set_new(o, "ms_area", jreal(pk->ms_area));
    json_object_set_new(o, "depth", jreal(pk->depth));
    json_object_set_new(o, "mouth_centre", xyz_json(pk->mouth_centre));
    json_object_set_new(o, "deepest", xyz_json(pk->deepest));
    json_object_set_new(o, "lining_atoms", atoms_json(m, sel, pk->lining, pk->n_lining));
    json_object_set_new(o, "lining_residues", residues_json(m, sel->atom, pk->lining, pk->n_lining));
    return o;
}

static json_t *report_json(const char *path, const cav *c, const mm_mol *m,
                           const mm_selection *sel, double probe)
{
    size_t np[3] = {0, 0, 0};
    for (size_t i = 0; i < c->p->n_pairs; i++)
        np[c->p->pairs[i].dim]++;
    json_t *vs = json_array(), *ps = json_array();
    json_t *tr = mm_report_tunnels_json(path, c->tn, m->atoms, c->sphere_atom);
    json_t *ts = json_incref(json_object_get(tr, "tunnels"));
    json_decref(tr);
    for (size_t k = 0; vs && k < c->v->n; k++)
        json_array_append_new(vs, void_json(c, k, m, sel, probe));
    for (size_t k = 0; ps && k < c->pk->n; k++)
        json_array_append_new(ps, pocket_json(&c->pk->pockets[k], k, m, sel));
    return json_pack(
        "{s:s,s:f,s:s,s:[I,I,I],s:{s:I,s:I,s:I},s:o,s:o,s:o,s:{s:[I,I,I],s:s}}", "file", path,
        "probe", probe, "volume_model", "sa_*: solvent-accessible (probe-centre); ms_*: "
        "molecular-surface (the space the probe sweeps)",
        "betti", (json_int_t)c->t->beta0, (json_int_t)c->t->beta1, (json_int_t)c->t->beta2,
        "counts", "voids", (json_int_t)c->v->n, "pockets", (json_int_t)c->pk->n, "tunnels",
        (json_int_t)c->tn->n, "voids", vs, "pockets", ps, "tunnels", ts ? ts : json_array(),
        "persistence",
        "pairs", (json_int_t)np[0], (json_int_t)np[1], (json_int_t)np[2], "units",
        "alpha: growth of squared radii (Å²); *_probe, *_radius: probe radius (Å)");
}

/* Up to 6 residues of a lining, then how many more. */
static void residues_text(FILE *f, const mm_mol *m, const size_t *atom, const size_t *l,
                          size_t n)
{
    json_t *r = residues_json(m, atom, l, n);
    size_t nr = json_array_size(r);
    for (size_t i = 0; i < nr && i < 6; i++)
        fprintf(f, "%s%s", i ? ", " : "", json_string_value(json_array_get(r, i)));
    if (nr > 6)
        fprintf(f, " (+%zu)", nr - 6);
    json_decref(r);
}

static void voids_text(FILE *f, const cav *c, const mm_mol *m, const mm_selection *sel,
                       double probe)
{
    fprintf(f, "\nvoids (closes/fills: the probe radius, Å, at which its last mouth closed and "
               "at which it fills)\n");
    fprintf(f, "%4s %10s %9s %10s %9s %9s %7s %7s  %s\n", "id", "SA_vol_A3", "SA_area_A2",
            "MS_vol_A3", "MS_area_A2", "clearance", "closes", "fills", "lining residues");
    for (size_t k = 0; k < c->v->n; k++) {
        const mm_void *v = &c->v->voids[k];
        double b = NAN, d = NAN, s;
        if (c->void_pair[k] != MM_PERSIST_NONE)
            pair_probes(c, c->void_pair[k], probe, &b, &d, &s);
        fprintf(f, "%4zu %10.3f %9.3f %10.3f %9.3f %9.3f %7.3f %7.3f  ", k + 1, v->volume,
                v->area, v->ms_volume, v->ms_area, v->clearance, b, d);
        residues_text(f, m, sel->atom, v->lining, v->n_lining);
        fputc('\n', f);
    }
}

static void pockets_text(FILE *f, const cav *c, const mm_mol *m, const mm_selection *sel)
{
    fprintf(f, "\npockets, ranked by persistence (fill - mouth: probe radii, Å)\n");
    fprintf(f, "%4s %6s %6s %8s %8s %7s %7s %7s %10s %9s %10s %9s %7s  %s\n", "rank",
            "parent", "mouths", "mouth_A2", "narrow_r", "mouth_r", "fill_r", "persist",
            "SA_vol_A3", "SA_area_A2", "MS_vol_A3", "MS_area_A2", "depth", "lining residues");
    for (size_t k = 0; k < c->pk->n; k++) {
        const mm_pocket *pk = &c->pk->pockets[k];
        char par[24] = "-";
        if (pk->parent != MM_PERSIST_NONE)
            snprintf(par, sizeof par, "%zu", pk->parent + 1);
        fprintf(f, "%4zu %6s %6zu %8.2f %8.3f %7.3f %7.3f %7.3f %10.3f %9.3f %10.3f %9.3f %7.2f  ",
                k + 1, par, pk->n_mouths, pk->mouth_area, pk->narrowest_mouth, pk->mouth_radius,
                pk->fill_radius, pk->persistence, pk->sa_volume, pk->sa_area, pk->ms_volume,
                pk->ms_area, pk->depth);
        residues_text(f, m, sel->atom, pk->lining, pk->n_lining);
        fputc('\n', f);
    }
}

/* One row per tunnel, in rank order as `molmorph tunnels`. */
static void tunnels_text(FILE *f, const cav *c, const mm_mol *m)
{
    fprintf(f, "\ntunnels, widest bottleneck first (bottleneck: radius of the largest probe "
               "that passes, Å)\n");
    fprintf(f, "%4s %10s %9s %8s  %s\n", "id", "bottleneck", "length_A", "openings",
            "bottleneck residues");
    for (size_t k = 0; k < c->tn->n; k++) {
        const mm_tunnel *u = &c->tn->t[k];
        fprintf(f, "%4zu %10.3f %9.2f %8d  ", k + 1, u->bottleneck, u->length, u->n_openings);
        residues_text(f, m, c->sphere_atom, u->ring, u->n_ring);
        fputc('\n', f);
    }
}

static int report_text(FILE *f, const char *path, const cav *c, const mm_mol *m,
                       const mm_selection *sel, const mm_spheres *s, double probe)
{
    size_t np[3] = {0, 0, 0};
    for (size_t i = 0; i < c->p->n_pairs; i++)
        np[c->p->pairs[i].dim]++;
    fprintf(f, "cavities that hold a %g Å probe: %zu %s, %zu %s, %zu %s\n", probe, c->v->n,
            plural(c->v->n, "void", "voids"), c->pk->n, plural(c->pk->n, "pocket", "pockets"),
            c->tn->n, plural(c->tn->n, "tunnel", "tunnels"));
    fprintf(f, "%s: %zu spheres, betti %ld %ld %ld; volumes and areas: SA (probe-centre) and "
               "MS (probe-swept) models\n", path, s->n, c->t->beta0, c->t->beta1, c->t->beta2);
    fprintf(f, "persistence pairs: %zu (dim 0), %zu (dim 1), %zu (dim 2)\n", np[0], np[1], np[2]);
    voids_text(f, c, m, sel, probe);
    pockets_text(f, c, m, sel);
    tunnels_text(f, c, m);
    return ferror(f) ? -1 : 0;
}

int mm_cli_cmd_cavities(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"json", no_argument, NULL, 'j'}, {"output", required_argument, NULL, 'o'},
        {"min-persistence", required_argument, NULL, 'm'},
        MM_CLI_INPUT_LONGOPTS, {NULL, 0, NULL, 0}};
    mm_cli_input_opts in;
    mm_pocket_opts po;
    int opt, r, as_json = 0;
    const char *outpath = NULL;
    mm_cli_input_opts_default(&in);
    mm_pocket_opts_default(&po);
    in.policy.probe = 1.4;
    optind = 1;
    while ((opt = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        char *end;
        if (opt == 'h')
            return mm_cli_help_cavities(stdout), MM_CLI_EXIT_OK;
        if (opt == 'j')
            as_json = 1;
        else if (opt == 'o')
            outpath = optarg;
        else if (opt == 'm') {
            po.min_persistence = strtod(optarg, &end);
            if (end == optarg || *end || !isfinite(po.min_persistence))
                return mm_cli_usage("cavities", "--min-persistence %s: not a number", optarg);
        } else if ((r = mm_cli_input_option("cavities", opt, optarg, &in)) <= 0)
            return r < 0 ? MM_CLI_EXIT_USAGE : mm_cli_usage("cavities", "unknown option");
    }
    if (optind != argc - 1)
        return mm_cli_usage("cavities", "needs exactly one input FILE");
    const mm_write_format *of;
    if (mm_cli_out_format("cavities", "-o", outpath, MM_WRITE_BIT(MM_WRITE_JSON)
                          | MM_WRITE_BIT(MM_WRITE_TEXT), as_json ? MM_WRITE_JSON : MM_WRITE_TEXT,
                          &of))
        return MM_CLI_EXIT_USAGE;
    if (as_json && of->kind != MM_WRITE_JSON)
        return mm_cli_usage("cavities", "--json with -o %s: a JSON report goes to a .json file",
                            outpath);
    as_json = of->kind == MM_WRITE_JSON;
    po.probe = in.policy.probe;
    mm_mol *mol;
    mm_selection *sel;
    mm_spheres *sph;
    mm_err err;
    mm_cli_out out;
    cav c;
    memset(&out, 0, sizeof out);
    memset(&c, 0, sizeof c);
    if ((r = mm_cli_load_pbc("cavities", argv[optind], &in, &mol, &sel, &sph, NULL)))
        return r;
    c.sphere_atom = sph->atom;
    int rc = analyze(sph, &po, &c, &err);
    if (!rc)
        rc = mm_cli_out_open(outpath, &out, &err);
    if (!rc) {
        int bad;
        if (as_json) {
            json_t *o = report_json(argv[optind], &c, mol, sel, in.policy.probe);
            bad = !o || mm_report_dump(o, out.f);
            json_decref(o);
        } else {
            bad = report_text(out.f, argv[optind], &c, mol, sel, sph, in.policy.probe) != 0;
        }
        if (bad)
            rc = mm_err_set(&err, MM_EIO, "%s: write error", outpath ? outpath : "-");
        rc = mm_cli_out_done(&out, rc, &err);
    }
    cav_free(&c);
    mm_spheres_free(sph);
    mm_selection_free(sel);
    mm_mol_free(mol);
    return rc ? mm_cli_fail("cavities", &err) : MM_CLI_EXIT_OK;
}
