// formats/cif.cpp — the mmCIF reader: gemmi's CIF parser behind
// formats/cif.h.  gemmi parses the text into a document (tags, loops and
// values); we take the _atom_site loop ourselves rather than through
// gemmi::Structure, so that every row becomes one mm_atom in file order and
// the author/label choice is ours.  No exception leaves this file: each
// exported function runs its body under mm_core::guarded, and parse errors
// are turned into `file:line: what` first.
#include "formats/cif.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include <gemmi/cif.hpp>
#include <gemmi/numb.hpp>

#include "core/elements.h"
#include "core/guard.hpp"

namespace cif = gemmi::cif;

namespace {

// Column positions in the table that atom_table() asks gemmi for.
// The coordinates come first: gemmi wants a required tag to find the loop.
enum {
    kX, kY, kZ, kId, kGroup, kSymbol, kLabelAtom, kAlt, kLabelComp, kLabelAsym, kLabelSeq,
    kIns, kOcc, kB, kCharge, kAuthSeq, kAuthComp, kAuthAsym, kAuthAtom, kModel
};

cif::Table atom_table(cif::Block &b)
{
    return b.find("_atom_site.", {"Cartn_x", "Cartn_y", "Cartn_z", "?id", "?group_PDB",
                                  "?type_symbol", "?label_atom_id", "?label_alt_id",
                                  "?label_comp_id", "?label_asym_id", "?label_seq_id",
                                  "?pdbx_PDB_ins_code", "?occupancy", "?B_iso_or_equiv",
                                  "?pdbx_formal_charge", "?auth_seq_id", "?auth_comp_id",
                                  "?auth_asym_id", "?auth_atom_id", "?pdbx_PDB_model_num"});
}

// What one row needs to say about itself in a message.
struct row_ctx {
    const char *source;
    size_t row;
    const std::string *id;
};

int row_fail(const row_ctx &c, const char *what, const std::string &value, mm_err *err)
{
    return mm_err_set(err, MM_EPARSE, "%s: _atom_site row %zu (id %s): %s '%s'", c.source,
                      c.row, c.id ? c.id->c_str() : "?", what, value.c_str());
}

// The value of column n of row, unquoted; "" for a missing column, '?' or '.'.
std::string text(cif::Table::Row &row, int n)
{
    if (!row.has(n))
        return std::string();
    const std::string &v = row[n];
    if (cif::is_null(v))
        return std::string();
    return cif::as_string(v);
}

// Copies s into out (size bytes with the NUL) or fails: ids are never cut.
int put_id(const row_ctx &c, const char *what, const std::string &s, char *out, size_t size,
           mm_err *err)
{
    if (s.size() >= size) {
        char msg[96];
        snprintf(msg, sizeof msg, "%s longer than %zu characters", what, size - 1);
        return row_fail(c, msg, s, err);
    }
    for (unsigned char ch : s)
        if (ch < 0x20 || ch == 0x7f)
            return row_fail(c, (std::string(what) + " holds a control character").c_str(), s, err);
    memcpy(out, s.c_str(), s.size() + 1);
    return MM_OK;
}

int number(const row_ctx &c, cif::Table::Row &row, int n, const char *what, double dflt,
           double *out, mm_err *err)
{
    if (!row.has(n) || cif::is_null(row[n])) {
        *out = dflt;
        return MM_OK;
    }
    const std::string &v = row[n];
    // as_number accepts a standard uncertainty, "1.234(5)", and gives NaN
    // for anything that is not a number.
    double d = cif::as_number(v);
    if (!std::isfinite(d) || std::fabs(d) > MM_COORD_MAX)
        return row_fail(c, what, v, err);
    *out = d;
    return MM_OK;
}

int integer(const row_ctx &c, const std::string &v, const char *what, long lo, long hi, long *out,
            mm_err *err)
{
    char *end;
    errno = 0;
    long k = strtol(v.c_str(), &end, 10);
    if (v.empty() || *end || errno || k < lo || k > hi)
        return row_fail(c, what, v, err);
    *out = k;
    return MM_OK;
}

// The element as mm_atom keeps it: "Fe" for "FE", "X" when unknown.
void element(const std::string &sym, mm_atom *a)
{
    int z = sym.size() <= 2 ? mm_element_number(sym.c_str()) : 0;
    const char *s = z > 0 ? mm_element_symbol(z) : nullptr;
    snprintf(a->element, sizeof a->element, "%s", s ? s : "X");
    a->element_inferred = 0;
}

int ids(const row_ctx &c, cif::Table::Row &row, int label, mm_atom *a, mm_err *err)
{
    std::string chain = text(row, label ? kLabelAsym : kAuthAsym);
    std::string comp = text(row, label ? kLabelComp : kAuthComp);
    std::string atom = text(row, label ? kLabelAtom : kAuthAtom);
    if (!label && !row.has(kAuthAsym))
        chain = text(row, kLabelAsym);
    if (!label && !row.has(kAuthComp))
        comp = text(row, kLabelComp);
    if (!label && !row.has(kAuthAtom))
        atom = text(row, kLabelAtom);
    if (put_id(c, "chain id", chain, a->chain, sizeof a->chain, err) ||
        put_id(c, "residue name", comp, a->resname, sizeof a->resname, err) ||
        put_id(c, "atom name", atom, a->name, sizeof a->name, err))
        return MM_EPARSE;
    std::string seq = label ? text(row, kLabelSeq) : std::string();
    std::string ins = text(row, kIns);
    if (seq.empty())
        seq = text(row, kAuthSeq);
    else
        ins.clear();  // a polymer's label_seq_id is unique without one
    if (seq.empty() && !row.has(kAuthSeq))
        seq = text(row, kLabelSeq);
    long v = 0;
    if (!seq.empty() && integer(c, seq, "residue number is not an integer", -99999999, 99999999, &v, err))
        return MM_EPARSE;
    a->resseq = (int)v;
    if (ins.size() > 1)
        return row_fail(c, "insertion code longer than 1 character", ins, err);
    a->icode = ins.empty() ? ' ' : ins[0];
    return MM_OK;
}

int other_fields(const row_ctx &c, cif::Table::Row &row, mm_atom *a, mm_err *err)
{
    std::string alt = text(row, kAlt);
    if (alt.size() > 1)
        return row_fail(c, "altloc longer than 1 character", alt, err);
    a->altloc = alt.empty() ? ' ' : alt[0];
    a->hetatm = text(row, kGroup) == "HETATM";
    element(text(row, kSymbol), a);
    long k = 0;
    std::string q = text(row, kCharge);
    if (!q.empty() && integer(c, q, "formal charge is not a small integer", -9, 9, &k, err))
        return MM_EPARSE;
    a->charge = (signed char)k;
    if (c.id && !cif::is_null(*c.id)) {
        char *end;
        long s = strtol(c.id->c_str(), &end, 10);
        a->serial = *end || s < 0 || s > 2147483647 ? 0 : (int)s;
    }
    static const char *const axis[3] = {"Cartn_x is not a number", "Cartn_y is not a number",
                                        "Cartn_z is not a number"};
    for (int d = 0; d < 3; d++) {
        if (!row.has(kX + d) || cif::is_null(row[kX + d]))
            return row_fail(c, axis[d], row.has(kX + d) ? row[kX + d] : std::string(), err);
        if (number(c, row, kX + d, axis[d], 0, &a->xyz[d], err))
            return MM_EPARSE;
    }
    if (number(c, row, kOcc, "occupancy is not a number", 1, &a->occupancy, err) ||
        number(c, row, kB, "B_iso_or_equiv is not a number", 0, &a->bfactor, err))
        return MM_EPARSE;
    return MM_OK;
}

// Opens a new model when pdbx_PDB_model_num changes (as gemmi does).
int model_of(const row_ctx &c, cif::Table::Row &row, mm_mol *m, std::string &current, mm_err *err)
{
    std::string num = text(row, kModel);
    if (m->nmodels && num == current)
        return MM_OK;
    long v = (long)m->nmodels + 1;
    if (!num.empty() && integer(c, num, "pdbx_PDB_model_num is not an integer", -2147483647L,
                                2147483647L, &v, err))
        return MM_EPARSE;
    current = num;
    return mm_mol_add_model(m, (int)v, err);
}

int read_atoms(cif::Table &t, const char *source, int label, mm_mol *m, mm_err *err)
{
    std::string model;
    size_t n = t.length();
    for (size_t i = 0; i < n; i++) {
        cif::Table::Row row = t[(int)i];
        row_ctx c = {source, i + 1, row.has(kId) ? &row[kId] : nullptr};
        mm_atom a;
        memset(&a, 0, sizeof a);
        int rc;
        if ((rc = model_of(c, row, m, model, err)) || (rc = ids(c, row, label, &a, err)) ||
            (rc = other_fields(c, row, &a, err)) || (rc = mm_mol_add_atom(m, &a, err)))
            return rc;
    }
    return MM_OK;
}

void read_cell_title(cif::Block &b, mm_mol *m)
{
    static const char *const tags[6] = {"_cell.length_a", "_cell.length_b", "_cell.length_c",
                                        "_cell.angle_alpha", "_cell.angle_beta",
                                        "_cell.angle_gamma"};
    int have = 0;
    for (int k = 0; k < 6; k++) {
        const std::string *v = b.find_value(tags[k]);
        if (v && !cif::is_null(*v)) {
            m->cell[k] = cif::as_number(*v);
            have += std::isfinite(m->cell[k]);
        }
    }
    m->has_cell = have == 6;
    const std::string *t = b.find_value("_struct.title");
    if (t && !cif::is_null(*t)) {
        std::string s = cif::as_string(*t);
        m->title = strdup(s.c_str());
    }
}

// The whole input as one buffer: mm_lines already handles gzip, standard
// input, BOMs and NUL bytes, so gemmi gets plain text.
int slurp(mm_lines *r, std::string &buf, mm_err *err)
{
    const char *line;
    size_t len;
    int rc;
    while ((rc = mm_lines_next(r, &line, &len, err)) == MM_OK) {
        buf.append(line, len);
        buf.push_back('\n');
    }
    return rc == MM_EEMPTY ? MM_OK : rc;
}

int parse(const std::string &buf, const char *name, cif::Document &doc, mm_err *err)
{
    try {
        doc = cif::read_memory(buf.data(), buf.size(), name);
    } catch (const tao::pegtl::parse_error &e) {
        const auto &pos = e.positions();
        if (pos.empty())
            return mm_err_set(err, MM_EPARSE, "%s: %s", name, e.what());
        std::string msg(e.message());
        return mm_err_set(err, MM_EPARSE, "%s:%zu: %s", name, pos.front().line, msg.c_str());
    }
    return MM_OK;
}

int read_body(mm_lines *r, const mm_cif_options *opt, mm_mol **out, mm_err *err)
{
    const char *name = mm_lines_name(r);
    std::string buf;
    cif::Document doc;
    int rc;
    if ((rc = slurp(r, buf, err)) || (rc = parse(buf, name, doc, err)))
        return rc;
    std::string().swap(buf);
    if (doc.blocks.empty())
        return mm_err_set(err, MM_EEMPTY, "%s: no data_ block", name);
    cif::Block &b = doc.blocks[0];
    cif::Table t = atom_table(b);
    if (!t.ok() || t.length() == 0)
        return mm_err_set(err, MM_EEMPTY, "%s: no _atom_site rows in data_%s", name, b.name.c_str());
    mm_mol *m;
    if ((rc = mm_mol_create(name, "cif", &m, err)))
        return rc;
    if (!(rc = read_atoms(t, name, opt && opt->label_ids, m, err)))
        read_cell_title(b, m);
    if (rc) {
        mm_mol_free(m);
        return rc;
    }
    *out = m;
    return MM_OK;
}

}  // namespace

extern "C" int mm_cif_read_lines(mm_lines *r, const mm_cif_options *opt, mm_mol **out, mm_err *err)
{
    return mm_core::guarded(err, mm_lines_name(r), [&] { return read_body(r, opt, out, err); });
}
