// formats/cif.cpp — the mmCIF reader: gemmi's CIF parser behind
// formats/cif.h.  gemmi's grammar (gemmi::cif::rules, on a PEGTL memory
// input) parses the text; we take the _atom_site loop ourselves rather than
// through gemmi::Structure, so that every row becomes one mm_atom in file
// order and the author/label choice is ours.
//
// Speed: gemmi's own parse actions copy every loop value into a
// std::string of a cif::Document, which for the _atom_site loop of a large
// entry means millions of strings and a vector that is reallocated and
// page-faulted into hundreds of megabytes: most of the read's time.  So
// our actions (cif_actions below) are gemmi's for everything except the
// values of the first block's _atom_site loop, which they turn into atoms
// row by row, straight from the text (views into the buffer, no copies).
// Anything else about the file (tags, pairs, other loops, frames, the
// checks for duplicates and missing values, the error messages) stays
// gemmi's.  When the first block has no such loop (an _atom_site given as
// pairs, or a loop without coordinates) the values were kept in the
// Document and gemmi's cif::Table reads them, through the same row code.
//
// No exception leaves this file: each exported function runs its body
// under mm_core::guarded, and parse errors are turned into `file:line: what`
// first.
#include "formats/cif.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>

#include <sys/stat.h>

#include <gemmi/cif.hpp>
#include <gemmi/numb.hpp>

#include "core/elements.h"
#include "core/guard.hpp"

namespace cif = gemmi::cif;

namespace {

// Column positions in the row: the order of kTags.
// The coordinates come first: gemmi wants a required tag to find the loop.
enum {
    kX, kY, kZ, kId, kGroup, kSymbol, kLabelAtom, kAlt, kLabelComp, kLabelAsym, kLabelSeq,
    kIns, kOcc, kB, kCharge, kAuthSeq, kAuthComp, kAuthAsym, kAuthAtom, kModel, kColumns
};

static const char *const kTags[kColumns] = {
    "Cartn_x", "Cartn_y", "Cartn_z", "id", "group_PDB", "type_symbol", "label_atom_id",
    "label_alt_id", "label_comp_id", "label_asym_id", "label_seq_id", "pdbx_PDB_ins_code",
    "occupancy", "B_iso_or_equiv", "pdbx_formal_charge", "auth_seq_id", "auth_comp_id",
    "auth_asym_id", "auth_atom_id", "pdbx_PDB_model_num"};

cif::Table atom_table(cif::Block &b)
{
    std::vector<std::string> tags;
    for (int k = 0; k < kColumns; k++)
        tags.push_back(std::string(k < 3 ? "" : "?") + kTags[k]);
    return b.find("_atom_site.", tags);
}

// One _atom_site row as the row code reads it: the raw value of each
// column (as written, quotes included) and whether the loop has it.
struct row_view {
    std::string_view v[kColumns];
    bool has[kColumns];
};

// What one row needs to say about itself in a message.
struct row_ctx {
    const char *source;
    size_t row;
    const std::string_view *id;
};

bool is_null(std::string_view v)
{
    return v.size() == 1 && (v[0] == '?' || v[0] == '.');
}

// gemmi::cif::as_string without the copy: the value without its quotes
// or text-field delimiters; "" for '?' and '.'.
std::string_view unquote(std::string_view v)
{
    if (v.empty() || is_null(v))
        return std::string_view();
    if (v[0] == '"' || v[0] == '\'')
        return v.substr(1, v.size() - 2);
    if (v[0] == ';' && v.size() > 2 && v[v.size() - 2] == '\n') {
        bool crlf = v[v.size() - 3] == '\r';
        return v.substr(1, v.size() - (crlf ? 4 : 3));
    }
    return v;
}

// gemmi::cif::as_number on a view: fast_float, with a standard uncertainty
// "1.234(5)" allowed; NaN for anything that is not a number.
double as_number(std::string_view s)
{
    const char *start = s.data(), *end = s.data() + s.size();
    if (start < end && *start == '+')
        ++start;
    if (start == end)
        return NAN;
    char f = start[int(*start == '-' && start + 1 < end)] | 0x20;
    if (f == 'i' || f == 'n')
        return NAN;
    double d;
    auto r = fast_float::from_chars(start, end, d);
    if (r.ec != std::errc())
        return NAN;
    if (r.ptr < end && *r.ptr == '(') {
        const char *p = r.ptr + 1;
        while (p < end && *p >= '0' && *p <= '9')
            ++p;
        if (p < end && *p == ')')
            r.ptr = p + 1;
    }
    return r.ptr == end ? d : NAN;
}

// strtol on a view (which is not NUL-terminated): 1 when all of v is a
// number that fits a long.
int to_long(std::string_view v, long *out)
{
    char small[64];
    std::string big;
    const char *s = small;
    if (v.size() < sizeof small) {
        memcpy(small, v.data(), v.size());
        small[v.size()] = 0;
    } else {
        big.assign(v);
        s = big.c_str();
    }
    char *end;
    errno = 0;
    long k = strtol(s, &end, 10);
    if (v.empty() || *end || errno)
        return 0;
    *out = k;
    return 1;
}

int row_fail(const row_ctx &c, const char *what, std::string_view value, mm_err *err)
{
    std::string_view id = c.id ? *c.id : std::string_view("?");
    return mm_err_set(err, MM_EPARSE, "%s: _atom_site row %zu (id %.*s): %s '%.*s'", c.source,
                      c.row, (int)id.size(), id.data(), what, (int)value.size(), value.data());
}

// The value of column n, unquoted; "" for a missing column, '?' or '.'.
std::string_view text(const row_view &row, int n)
{
    return row.has[n] ? unquote(row.v[n]) : std::string_view();
}

// Copies s into out (size bytes with the NUL) or fails: ids are never cut.
int put_id(const row_ctx &c, const char *what, std::string_view s, char *out, size_t size,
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
    memcpy(out, s.data(), s.size());
    out[s.size()] = 0;
    return MM_OK;
}

int number(const row_ctx &c, const row_view &row, int n, const char *what, double dflt,
           double *out, mm_err *err)
{
    if (!row.has[n] || is_null(row.v[n])) {
        *out = dflt;
        return MM_OK;
    }
    double d = as_number(row.v[n]);
    if (!std::isfinite(d) || std::fabs(d) > MM_COORD_MAX)
        return row_fail(c, what, row.v[n], err);
    *out = d;
    return MM_OK;
}

int integer(const row_ctx &c, std::string_view v, const char *what, long lo, long hi, long *out,
            mm_err *err)
{
    long k;
    if (!to_long(v, &k) || k < lo || k > hi)
        return row_fail(c, what, v, err);
    *out = k;
    return MM_OK;
}

// The element as mm_atom keeps it: "Fe" for "FE", "X" when unknown.
void element(std::string_view sym, mm_atom *a)
{
    char s2[3] = {0, 0, 0};
    memcpy(s2, sym.data(), sym.size() <= 2 ? sym.size() : 0);
    int z = sym.size() <= 2 ? mm_element_number(s2) : 0;
    const char *s = z > 0 ? mm_element_symbol(z) : nullptr;
    snprintf(a->element, sizeof a->element, "%s", s ? s : "X");
    a->element_inferred = 0;
}

int ids(const row_ctx &c, const row_view &row, int label, mm_atom *a, mm_err *err)
{
    std::string_view chain = text(row, label ? kLabelAsym : kAuthAsym);
    std::string_view comp = text(row, label ? kLabelComp : kAuthComp);
    std::string_view atom = text(row, label ? kLabelAtom : kAuthAtom);
    if (!label && !row.has[kAuthAsym])
        chain = text(row, kLabelAsym);
    if (!label && !row.has[kAuthComp])
        comp = text(row, kLabelComp);
    if (!label && !row.has[kAuthAtom])
        atom = text(row, kLabelAtom);
    if (put_id(c, "chain id", chain, a->chain, sizeof a->chain, err) ||
        put_id(c, "residue name", comp, a->resname, sizeof a->resname, err) ||
        put_id(c, "atom name", atom, a->name, sizeof a->name, err))
        return MM_EPARSE;
    std::string_view seq = label ? text(row, kLabelSeq) : std::string_view();
    std::string_view ins = text(row, kIns);
    if (seq.empty())
        seq = text(row, kAuthSeq);
    else
        ins = std::string_view();  // a polymer's label_seq_id is unique without one
    if (seq.empty() && !row.has[kAuthSeq])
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

int other_fields(const row_ctx &c, const row_view &row, mm_atom *a, mm_err *err)
{
    std::string_view alt = text(row, kAlt);
    if (alt.size() > 1)
        return row_fail(c, "altloc longer than 1 character", alt, err);
    a->altloc = alt.empty() ? ' ' : alt[0];
    a->hetatm = text(row, kGroup) == "HETATM";
    element(text(row, kSymbol), a);
    long k = 0;
    std::string_view q = text(row, kCharge);
    if (!q.empty() && integer(c, q, "formal charge is not a small integer", -9, 9, &k, err))
        return MM_EPARSE;
    a->charge = (signed char)k;
    if (c.id && !is_null(*c.id)) {
        long s;
        a->serial = !to_long(*c.id, &s) || s < 0 || s > 2147483647 ? 0 : (int)s;
    }
    static const char *const axis[3] = {"Cartn_x is not a number", "Cartn_y is not a number",
                                        "Cartn_z is not a number"};
    for (int d = 0; d < 3; d++) {
        if (!row.has[kX + d] || is_null(row.v[kX + d]))
            return row_fail(c, axis[d], row.has[kX + d] ? row.v[kX + d] : std::string_view(), err);
        if (number(c, row, kX + d, axis[d], 0, &a->xyz[d], err))
            return MM_EPARSE;
    }
    if (number(c, row, kOcc, "occupancy is not a number", 1, &a->occupancy, err) ||
        number(c, row, kB, "B_iso_or_equiv is not a number", 0, &a->bfactor, err))
        return MM_EPARSE;
    return MM_OK;
}

// Turns rows into atoms, one at a time and in file order; a new model
// opens when pdbx_PDB_model_num changes (as gemmi does).
struct atom_reader {
    const char *source;
    int label;
    mm_mol *m;
    std::string model;  // pdbx_PDB_model_num of the current model
    size_t rows = 0;

    int model_of(const row_ctx &c, const row_view &row, mm_err *err)
    {
        std::string_view num = text(row, kModel);
        if (m->nmodels && num == model)
            return MM_OK;
        long v = (long)m->nmodels + 1;
        if (!num.empty() && integer(c, num, "pdbx_PDB_model_num is not an integer",
                                    -2147483647L, 2147483647L, &v, err))
            return MM_EPARSE;
        model.assign(num);
        return mm_mol_add_model(m, (int)v, err);
    }

    int add(const row_view &row, mm_err *err)
    {
        rows++;
        row_ctx c = {source, rows, row.has[kId] ? &row.v[kId] : nullptr};
        mm_atom a;
        memset(&a, 0, sizeof a);
        int rc;
        if ((rc = model_of(c, row, err)) || (rc = ids(c, row, label, &a, err)) ||
            (rc = other_fields(c, row, &a, err)) || (rc = mm_mol_add_atom(m, &a, err)))
            return rc;
        return MM_OK;
    }
};

// The fallback: the rows of gemmi's cif::Table over the Document.
int read_table(cif::Table &t, atom_reader &ar, mm_err *err)
{
    size_t n = t.length();
    row_view rv;
    for (size_t i = 0; i < n; i++) {
        cif::Table::Row row = t[(int)i];
        for (int k = 0; k < kColumns; k++) {
            rv.has[k] = row.has(k);
            rv.v[k] = rv.has[k] ? std::string_view(row[k]) : std::string_view();
        }
        int rc = ar.add(rv, err);
        if (rc)
            return rc;
    }
    return MM_OK;
}

// The parse state: gemmi's Document (which gemmi's actions fill) and the
// capture of the first block's _atom_site loop.
struct parse_state : cif::Document {
    enum { kUndecided, kOther, kAtoms, kDone } mode = kUndecided;
    atom_reader *atoms = nullptr;
    std::vector<int> pos_to_col;  // loop position -> our column (-1: not ours)
    size_t ntags = 0, k = 0;  // values per row, position in the row
    row_view row;
    int rc = MM_OK;        // the first error in a row; later rows are skipped
    mm_err *err = nullptr;

    // At a loop's first value: is it the _atom_site loop we take?
    void decide(const cif::Loop &loop)
    {
        mode = kOther;
        if (blocks.size() != 1 || items_ != &blocks[0].items || !atoms)
            return;
        pos_to_col.assign(loop.tags.size(), -1);
        for (int c = 0; c < kColumns; c++) {
            int p = loop.find_tag(std::string("_atom_site.") + kTags[c]);
            row.has[c] = p >= 0;
            row.v[c] = std::string_view();
            if (p >= 0)
                pos_to_col[p] = c;
            else if (c < 3)
                return;  // no coordinates: not the loop cif::Table would find
        }
        ntags = loop.tags.size();
        k = 0;
        mode = kAtoms;
    }

    void value(const char *p, size_t n)
    {
        int c = pos_to_col[k];
        if (c >= 0)
            row.v[c] = std::string_view(p, n);
        if (++k == ntags) {
            k = 0;
            if (rc == MM_OK)
                rc = atoms->add(row, err);
        }
    }
};

template<typename Rule> struct cif_actions : cif::Action<Rule> {};

template<> struct cif_actions<cif::rules::str_loop> {
    template<typename Input> static void apply(const Input &in, parse_state &st)
    {
        cif::Action<cif::rules::str_loop>::apply(in, st);
        if (st.mode != parse_state::kDone)
            st.mode = parse_state::kUndecided;
    }
};

template<> struct cif_actions<cif::rules::loop_value> {
    template<typename Input> static void apply(const Input &in, parse_state &st)
    {
        if (st.mode == parse_state::kUndecided)
            st.decide(st.items_->back().loop);
        if (st.mode == parse_state::kAtoms)
            st.value(in.begin(), in.size());
        else
            cif::Action<cif::rules::loop_value>::apply(in, st);
    }
};

template<> struct cif_actions<cif::rules::loop> {
    template<typename Input> static void apply(const Input &in, parse_state &st)
    {
        if (st.mode != parse_state::kAtoms) {
            cif::Action<cif::rules::loop>::apply(in, st);
            return;
        }
        if (st.k != 0)
            throw tao::pegtl::parse_error("Wrong number of values in the loop", in);
        st.mode = parse_state::kDone;
    }
};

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
// input, BOMs and NUL bytes, so gemmi gets plain text.  The buffer is
// reserved from the file's size (five times it for gzip, a typical ratio
// for mmCIF), since growing a string of tens of megabytes line by line
// copied it over and over and was a third of the read.
int slurp(mm_lines *r, std::string &buf, mm_err *err)
{
    const char *line;
    size_t len;
    int rc;
    struct stat st;
    const char *name = mm_lines_name(r);
    if (stat(name, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
        size_t n = strlen(name), size = (size_t)st.st_size;
        bool gz = n > 3 && strcmp(name + n - 3, ".gz") == 0;
        buf.reserve(gz && size < SIZE_MAX / 8 ? size * 5 : size + 1);
    }
    while ((rc = mm_lines_next(r, &line, &len, err)) == MM_OK) {
        buf.append(line, len);
        buf.push_back('\n');
    }
    return rc == MM_EEMPTY ? MM_OK : rc;
}

// gemmi::cif::read_memory with our actions: the same grammar, error
// class and checks afterwards.
int parse(const std::string &buf, const char *name, parse_state &st, mm_err *err)
{
    try {
        tao::pegtl::memory_input<> in(buf.data(), buf.size(), name);
        st.source = in.source();
        tao::pegtl::parse<cif::rules::file, cif_actions, cif::Errors>(in, st);
        cif::check_for_missing_values(st);
        cif::check_for_duplicates(st);
    } catch (const tao::pegtl::parse_error &e) {
        const auto &pos = e.positions();
        if (pos.empty())
            return mm_err_set(err, MM_EPARSE, "%s: %s", name, e.what());
        std::string msg(e.message());
        return mm_err_set(err, MM_EPARSE, "%s:%zu: %s", name, pos.front().line, msg.c_str());
    }
    return MM_OK;
}

// Parses the buffer into m: the atoms straight from the text, or, when
// the first block has no _atom_site loop, from the Document.
int read_doc(const std::string &buf, const char *name, atom_reader &ar, mm_err *err)
{
    parse_state st;
    st.atoms = &ar;
    st.err = err;
    int rc;
    if ((rc = parse(buf, name, st, err)))
        return rc;
    if (st.blocks.empty())
        return mm_err_set(err, MM_EEMPTY, "%s: no data_ block", name);
    cif::Block &b = st.blocks[0];
    if (st.mode == parse_state::kDone) {
        if (st.rc)
            return st.rc;
    } else {
        cif::Table t = atom_table(b);
        if (t.ok() && (rc = read_table(t, ar, err)))
            return rc;
    }
    if (ar.rows == 0)
        return mm_err_set(err, MM_EEMPTY, "%s: no _atom_site rows in data_%s", name, b.name.c_str());
    read_cell_title(b, ar.m);
    return MM_OK;
}

int read_body(mm_lines *r, const mm_cif_options *opt, mm_mol **out, mm_err *err)
{
    const char *name = mm_lines_name(r);
    std::string buf;
    int rc;
    if ((rc = slurp(r, buf, err)))
        return rc;
    mm_mol *m;
    if ((rc = mm_mol_create(name, "cif", &m, err)))
        return rc;
    // Owned here until success, also when gemmi throws past read_doc.
    std::unique_ptr<mm_mol, void (*)(mm_mol *)> own(m, mm_mol_free);
    atom_reader ar = {name, opt && opt->label_ids, m, std::string()};
    if ((rc = read_doc(buf, name, ar, err)))
        return rc;
    *out = own.release();
    return MM_OK;
}

}  // namespace

extern "C" int mm_cif_read_lines(mm_lines *r, const mm_cif_options *opt, mm_mol **out, mm_err *err)
{
    return mm_core::guarded(err, mm_lines_name(r), [&] { return read_body(r, opt, out, err); });
}
