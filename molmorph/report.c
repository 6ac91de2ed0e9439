#include "molmorph/report.h"

#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"

uint64_t *mm_report_keys(const mm_mol *m, const mm_selection *sel)
{
    uint64_t *k = mm_alloc_array(sel->n, sizeof *k);
    for (size_t i = 0; k && i < sel->n; i++) {
        const mm_atom *a = &m->atoms[sel->atom[i]];
        k[i] = mm_track_atom_key(a->chain, a->resseq, a->icode, a->name);
    }
    return k;
}

void mm_report_lining_residues(const mm_atom *lining, const mm_void_summary *v, char *buf,
                               size_t size)
{
    const mm_atom *prev = NULL;
    size_t used = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < v->n_lining && used + 1 < size; i++) {
        const mm_atom *a = &lining[i];
        if (prev && !strcmp(prev->chain, a->chain) && prev->resseq == a->resseq
            && prev->icode == a->icode)
            continue;
        int n = snprintf(buf + used, size - used, "%s%s %d%s%s", used ? ", " : "", a->resname,
                         a->resseq, a->chain[0] ? ":" : "", a->chain);
        used += n > 0 ? (size_t)n : 0;
        prev = a;
    }
}

json_t *mm_report_void_json(const mm_atom *lining, const mm_void_summary *v, int id, long track)
{
    json_t *atoms = json_array(), *res = json_array();
    const mm_atom *prev = NULL;
    for (size_t i = 0; i < v->n_lining; i++) {
        const mm_atom *a = &lining[i];
        json_array_append_new(atoms, json_pack("{s:s,s:s,s:i,s:s,s:i}", "chain", a->chain,
                                               "resname", a->resname, "resseq", a->resseq,
                                               "name", a->name, "serial", a->serial));
        if (!prev || strcmp(prev->chain, a->chain) || prev->resseq != a->resseq
            || prev->icode != a->icode) {
            char r[32];
            snprintf(r, sizeof r, "%s %d%s%s", a->resname, a->resseq, a->chain[0] ? ":" : "",
                     a->chain);
            json_array_append_new(res, json_string(r));
        }
        prev = a;
    }
    json_t *o = json_pack("{s:i}", "id", id);
    if (track >= 0)
        json_object_set_new(o, "track", json_integer(track));
    json_object_set_new(o, "volume", json_real(v->volume));
    json_object_set_new(o, "area", json_real(v->area));
    json_object_set_new(o, "clearance", json_real(v->clearance));
    json_object_set_new(o, "center", json_pack("[f,f,f]", v->centre[0], v->centre[1], v->centre[2]));
    json_object_set_new(o, "atoms", atoms);
    json_object_set_new(o, "lining_residues", res);
    return o;
}

void mm_report_void_atom(mm_atom *a, int id, const double *centre, double radius, double occ)
{
    memset(a, 0, sizeof *a);
    a->serial = 0;
    snprintf(a->name, sizeof a->name, "VOI");
    snprintf(a->name_raw, sizeof a->name_raw, " VOI");
    snprintf(a->resname, sizeof a->resname, "VOI");
    snprintf(a->chain, sizeof a->chain, "V");
    snprintf(a->element, sizeof a->element, "X");
    a->altloc = a->icode = ' ';
    a->hetatm = 1;
    a->resseq = id;
    memcpy(a->xyz, centre, sizeof a->xyz);
    a->occupancy = occ;
    a->bfactor = radius;
}

int mm_report_dump(json_t *o, FILE *f)
{
    return json_dumpf(o, f, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(8)) == 0
        && fputc('\n', f) != EOF ? 0 : -1;
}
