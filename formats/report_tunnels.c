/* formats/report_tunnels.c — JSON and text for core/tunnels (see
 * formats/report_tunnels.h). */
#include "formats/report_tunnels.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "formats/report.h"

/* x without a negative zero (nor a "-0.000" in the table). */
static double tidy(double x, double eps)
{
    return fabs(x) < eps ? 0.0 : x;
}

static size_t atom_of(const size_t *sphere_atom, size_t s)
{
    return sphere_atom ? sphere_atom[s] : s;
}

static int same_residue(const mm_atom *a, const mm_atom *b)
{
    return !strcmp(a->chain, b->chain) && a->resseq == b->resseq && a->icode == b->icode
           && !strcmp(a->resname, b->resname);
}

/* "RES 56D:A", as the voids report writes residues. */
static void residue_label(char *buf, size_t size, const mm_atom *a)
{
    char ic[2] = {a->icode != ' ' ? a->icode : '\0', '\0'};
    snprintf(buf, size, "%s %d%s%s%s", a->resname, a->resseq, ic, a->chain[0] ? ":" : "",
             a->chain);
}

/* The residues of n spheres, each once, in the order of their first atom
 * in the file. */
static json_t *residues_json(const size_t *s, size_t n, const mm_atom *atoms,
                             const size_t *sphere_atom)
{
    json_t *out = json_array();
    size_t *idx = mm_alloc_array(n, sizeof *idx);
    if (!out || !idx) {
        free(idx);
        json_decref(out);
        return NULL;
    }
    for (size_t i = 0; i < n; i++)
        idx[i] = atom_of(sphere_atom, s[i]);
    for (size_t i = 1; i < n; i++)
        for (size_t j = i; j > 0 && idx[j - 1] > idx[j]; j--) {
            size_t t = idx[j];
            idx[j] = idx[j - 1];
            idx[j - 1] = t;
        }
    for (size_t i = 0; i < n; i++) {
        int seen = 0;
        for (size_t j = 0; j < i && !seen; j++)
            seen = same_residue(&atoms[idx[j]], &atoms[idx[i]]);
        if (!seen) {
            char r[48];
            residue_label(r, sizeof r, &atoms[idx[i]]);
            json_array_append_new(out, mm_report_text(r));
        }
    }
    free(idx);
    return out;
}

/* Atom serials (or sphere indices from 0 without atoms). */
static json_t *atoms_json(const size_t *s, size_t n, const mm_atom *atoms,
                          const size_t *sphere_atom)
{
    json_t *out = json_array();
    for (size_t i = 0; out && i < n; i++)
        json_array_append_new(out, json_integer(atoms ? atoms[atom_of(sphere_atom, s[i])].serial
                                                      : (json_int_t)s[i]));
    return out;
}

static json_t *xyz_json(const double *x)
{
    return json_pack("[f,f,f]", tidy(x[0], 1e-12), tidy(x[1], 1e-12), tidy(x[2], 1e-12));
}

static json_t *tunnel_json(const mm_tunnel *u, int id, const mm_atom *atoms,
                           const size_t *sphere_atom)
{
    json_t *o = json_pack("{s:i,s:f,s:o,s:f}", "id", id, "bottleneck_radius", u->bottleneck,
                          "bottleneck_center", xyz_json(u->bottleneck_xyz), "length", u->length);
    json_t *op = json_array(), *cl = json_array();
    if (!o || !op || !cl) {
        json_decref(o);
        json_decref(op);
        json_decref(cl);
        return NULL;
    }
    for (int k = 0; k < u->n_openings; k++)
        json_array_append_new(op, json_pack("{s:o,s:f}", "center", xyz_json(u->opening_xyz[k]),
                                            "radius", u->opening_radius[k]));
    json_object_set_new(o, "openings", op);
    if (atoms) {
        json_object_set_new(o, "bottleneck_residues",
                            residues_json(u->ring, u->n_ring, atoms, sphere_atom));
        json_object_set_new(o, "lining_residues",
                            residues_json(u->lining, u->n_lining, atoms, sphere_atom));
    }
    json_object_set_new(o, "bottleneck_atoms", atoms_json(u->ring, u->n_ring, atoms, sphere_atom));
    json_object_set_new(o, "lining_atoms", atoms_json(u->lining, u->n_lining, atoms, sphere_atom));
    for (size_t k = 0; k < u->n_path; k++) {
        const double *x = u->path_xyz + 3 * k;
        json_array_append_new(cl, json_pack("[f,f,f,f]", tidy(x[0], 1e-12), tidy(x[1], 1e-12),
                                            tidy(x[2], 1e-12), u->path_radius[k]));
    }
    json_object_set_new(o, "centerline", cl);
    return o;
}

json_t *mm_report_tunnels_json(const char *path, const mm_tunnels *t, const mm_atom *atoms,
                               const size_t *sphere_atom)
{
    json_t *arr = json_array();
    for (size_t i = 0; arr && i < t->n; i++) {
        json_t *u = tunnel_json(&t->t[i], (int)i + 1, atoms, sphere_atom);
        if (!u) {
            json_decref(arr);
            return NULL;
        }
        json_array_append_new(arr, u);
    }
    if (!arr)
        return NULL;
    return json_pack("{s:o,s:f,s:I,s:I,s:I,s:o}", "file", mm_report_text(path), "probe", t->probe,
                     "beta1", (json_int_t)t->beta1, "count", (json_int_t)t->n, "unresolved",
                     (json_int_t)(t->beta1 - (long)t->n), "tunnels", arr);
}

/* The residues of n spheres as one text line ("-" when none). */
static void residues_line(FILE *f, const char *what, const size_t *s, size_t n,
                          const mm_atom *atoms, const size_t *sphere_atom)
{
    fprintf(f, "  %s:", what);
    json_t *r = atoms ? residues_json(s, n, atoms, sphere_atom) : NULL;
    size_t i;
    json_t *v;
    if (r) {
        json_array_foreach(r, i, v) fprintf(f, "%s %s", i ? "," : "", json_string_value(v));
    } else {
        for (i = 0; i < n; i++)
            fprintf(f, "%s %zu", i ? "," : "", s[i]);
    }
    fprintf(f, "%s\n", n ? "" : " -");
    json_decref(r);
}

int mm_report_tunnels_write_text(FILE *f, const char *path, const mm_tunnels *t,
                                 const mm_atom *atoms, const size_t *sphere_atom)
{
    fprintf(f, "%s: tunnels that pass a %.2f Å probe: %zu (beta1 of the union inflated by the"
            " probe: %ld)\n", path, t->probe, t->n, t->beta1);
    if (t->beta1 > (long)t->n)
        fprintf(f, "%ld not resolved: the centres span less than 3 dimensions\n",
                t->beta1 - (long)t->n);
    if (t->n)
        fprintf(f, "tunnel  bottleneck Å  length Å  openings  bottleneck centre"
                "            lining spheres\n");
    for (size_t i = 0; i < t->n; i++) {
        const mm_tunnel *u = &t->t[i];
        fprintf(f, "%6zu  %12.3f  %8.2f  %8d  %8.3f %8.3f %8.3f  %14zu\n", i + 1, u->bottleneck,
                u->length, u->n_openings, tidy(u->bottleneck_xyz[0], 5e-4),
                tidy(u->bottleneck_xyz[1], 5e-4), tidy(u->bottleneck_xyz[2], 5e-4), u->n_lining);
    }
    for (size_t i = 0; i < t->n; i++) {
        const mm_tunnel *u = &t->t[i];
        fprintf(f, "tunnel %zu: bottleneck %.3f Å, length %.2f Å", i + 1, u->bottleneck,
                u->length);
        for (int k = 0; k < u->n_openings; k++)
            fprintf(f, "%s(%.2f %.2f %.2f)", k ? " and " : ", openings at ",
                    tidy(u->opening_xyz[k][0], 5e-3), tidy(u->opening_xyz[k][1], 5e-3),
                    tidy(u->opening_xyz[k][2], 5e-3));
        fprintf(f, "\n");
        residues_line(f, "at the bottleneck", u->ring, u->n_ring, atoms, sphere_atom);
        residues_line(f, "lining", u->lining, u->n_lining, atoms, sphere_atom);
    }
    return ferror(f) ? -1 : 0;
}
