/* tests/test_atomsel.c — the selection language of core/atomsel.h.
 *
 * Precedence is checked against the explicitly parenthesized forms (on
 * atoms where the two readings differ), ranges against the lists they
 * stand for, insertion codes against the residue order by number then
 * code, wildcards against literal lists, "within" against a brute-force
 * distance scan, errors against the column of the offending token, and the
 * atom policy (core/select.h) against the water/hydrogen rule.
 */
#include "core/atomsel.h"

#include "core/select.h"
#include "tests/check.h"

typedef struct t_atom {
    const char *name, *resname, *chain, *element;
    int resseq;
    char icode;
    int hetatm, serial;
} t_atom;

/* Twelve atoms: a protein residue with a hydrogen, insertion codes 56A/56B,
 * a second chain, a nucleotide, a heme iron and a water. */
static const t_atom atoms[] = {
    {"N", "ALA", "A", "N", 1, ' ', 0, 10},    {"CA", "ALA", "A", "C", 1, ' ', 0, 11},
    {"CB", "ALA", "A", "C", 1, ' ', 0, 12},   {"H", "ALA", "A", "H", 1, ' ', 0, 13},
    {"CA", "GLY", "A", "C", 56, ' ', 0, 14},  {"CA", "SER", "A", "C", 56, 'A', 0, 15},
    {"CA", "THR", "A", "C", 56, 'B', 0, 16},  {"CA", "LYS", "B", "C", 57, ' ', 0, 17},
    {"P", "DA", "C", "P", 3, ' ', 0, 18},     {"C4'", "DA", "C", "C", 3, ' ', 0, 19},
    {"FE", "HEM", "A", "Fe", 200, ' ', 1, 20}, {"O", "HOH", "W", "O", 301, ' ', 1, 21},
};
#define NA (sizeof atoms / sizeof atoms[0])

static mm_mol *molecule(void)
{
    mm_mol *m;
    if (mm_mol_create("t", "pdb", &m, NULL))
        return NULL;
    for (size_t i = 0; i < NA; i++) {
        mm_atom a;
        memset(&a, 0, sizeof a);
        snprintf(a.name, sizeof a.name, "%s", atoms[i].name);
        snprintf(a.resname, sizeof a.resname, "%s", atoms[i].resname);
        snprintf(a.chain, sizeof a.chain, "%s", atoms[i].chain);
        snprintf(a.element, sizeof a.element, "%s", atoms[i].element);
        a.resseq = atoms[i].resseq;
        a.icode = atoms[i].icode;
        a.altloc = ' ';
        a.hetatm = (unsigned char)atoms[i].hetatm;
        a.serial = atoms[i].serial;
        a.xyz[0] = 2.0 * (double)i;   /* on a line, 2 Å apart */
        a.occupancy = 1;
        mm_mol_add_atom(m, &a, NULL);
    }
    return m;
}

static mm_mol *mol;

/* The selection as a string of 0/1 per atom, or "ERR". */
static const char *eval(const char *text, char *buf)
{
    mm_atomsel *s;
    unsigned char mask[NA];
    if (mm_atomsel_compile(text, &s, NULL) || mm_atomsel_eval(s, mol, 0, NA, mask, NULL))
        return "ERR";
    mm_atomsel_free(s);
    for (size_t i = 0; i < NA; i++)
        buf[i] = mask[i] ? '1' : '0';
    buf[NA] = '\0';
    return buf;
}

#define SAME(x, y)                                                                      \
    do {                                                                                \
        char b1_[NA + 1], b2_[NA + 1];                                                  \
        const char *r1_ = eval(x, b1_), *r2_ = eval(y, b2_);                            \
        CHECK_MSG(strcmp(r1_, "ERR") && !strcmp(r1_, r2_), "'%s' %s vs '%s' %s", x, r1_, y, \
                  r2_);                                                                 \
    } while (0)
#define DIFFER(x, y)                                                                    \
    do {                                                                                \
        char b1_[NA + 1], b2_[NA + 1];                                                  \
        const char *r1_ = eval(x, b1_), *r2_ = eval(y, b2_);                            \
        CHECK_MSG(strcmp(r1_, "ERR") && strcmp(r2_, "ERR") && strcmp(r1_, r2_),         \
                  "'%s' %s vs '%s' %s", x, r1_, y, r2_);                                \
    } while (0)

static void test_precedence(void)
{
    SAME("chain B or name CA and resid 1", "chain B or (name CA and resid 1)");
    DIFFER("chain B or name CA and resid 1", "(chain B or name CA) and resid 1");
    SAME("not chain A and name CA", "(not chain A) and name CA");
    DIFFER("not chain A and name CA", "not (chain A and name CA)");
    SAME("not not protein", "protein");
    SAME("chain A and name CA or chain C", "(chain A and name CA) or chain C");
    SAME("within 2.5 of resid 3 and element C", "(within 2.5 of resid 3) and element C");
    SAME("NOT Chain A AND NAME CA", "not chain A and name CA");
    SAME("((protein))", "protein");
    SAME("all and not none", "index 0-11");
    SAME("protein or not protein", "all");
}

static void test_values(void)
{
    SAME("resid 1-56", "resid 1 3 56");
    SAME("resid 1:56", "resid 1-56");
    SAME("resid 56", "name CA and resname GLY");            /* no icode: only 56 itself */
    SAME("resid 56A", "resname SER");
    SAME("resid 56A-57", "resname SER THR LYS");
    SAME("resid 56-56A", "resname GLY SER");
    SAME("resid 56B:300", "resname THR LYS HEM");
    SAME("resid -5-2", "resid 1");
    SAME("name C*", "name CA CB C4'");
    SAME("name ?A", "name CA");
    SAME("name *", "all");
    SAME("resname *A*", "resname ALA DA");
    SAME("element fe", "element Fe");
    SAME("element FE", "resname HEM");
    SAME("chain A B", "chain A or chain B");
    SAME("chainid B", "chain B");
    SAME("index 0:3", "resid 1");
    SAME("serial 18-19", "chain C");
    SAME("index 11 or serial 10", "resname HOH or name N");
}

static void test_flags(void)
{
    SAME("protein", "resname ALA GLY SER THR LYS");
    SAME("nucleic", "chain C");
    SAME("backbone", "name N CA P C4'");
    SAME("sidechain", "name CB");
    SAME("hetatm", "resname HEM HOH");
    SAME("ligand", "resname HEM");
    SAME("water", "resname HOH");
    SAME("hydrogen", "element H");
}

/* within D: every atom no farther than D from a selected atom, itself
 * included, by a linear scan over the line of atoms 2 Å apart. */
static void test_within(void)
{
    const double d[] = {0, 1.9, 2.0, 4.1, 30};
    for (size_t k = 0; k < sizeof d / sizeof d[0]; k++) {
        char text[64], want[NA + 1], buf[NA + 1];
        snprintf(text, sizeof text, "within %g of resname SER HEM", d[k]);
        for (size_t i = 0; i < NA; i++) {
            int hit = 0;
            for (size_t j = 0; j < NA; j++)
                if ((j == 5 || j == 10) && fabs(2.0 * ((double)i - (double)j)) <= d[k])
                    hit = 1;
            want[i] = hit ? '1' : '0';
        }
        want[NA] = '\0';
        CHECK_STR(eval(text, buf), want);
    }
    SAME("within 5 of none", "none");
}

static void check_error(const char *text, const char *what)
{
    mm_atomsel *s = NULL;
    mm_err err;
    mm_err_clear(&err);
    int rc = mm_atomsel_compile(text, &s, &err);
    CHECK_INT(rc, MM_EPARSE);
    CHECK_MSG(strstr(err.msg, what) != NULL, "'%s': \"%s\" lacks \"%s\"", text, err.msg, what);
    CHECK(s == NULL);
}

static void test_errors(void)
{
    check_error("protein and", "unexpected end at column 12");
    check_error("name CA or (resid 5", "unexpected end at column 20");
    check_error("chain A B and nme CA", "unexpected 'nme' at column 15");
    check_error("resid 1-x", "unexpected '1-x' at column 7");
    check_error("resid 5Ax", "column 7");
    check_error("index -1", "unexpected '-1' at column 7");
    check_error("within of protein", "unexpected 'of' at column 8");
    check_error("within 5 protein", "unexpected 'protein' at column 10");
    check_error("within -1 of protein", "column 8");
    check_error("protein water", "unexpected 'water' at column 9");
    check_error("protein )", "unexpected ')' at column 9");
    check_error("name", "unexpected end at column 5");
    check_error("  ", "empty selection");
    check_error("resid 99999999999", "column 7");
    char deep[1200];
    size_t n = 0;
    for (int i = 0; i < 300; i++)
        deep[n++] = '(';
    memcpy(deep + n, "all", 4);
    check_error(deep, "nested deeper than");
}

/* The atom policy with a selection: water and hydrogens stay dropped
 * unless the selection names them. */
static size_t kept(const char *text, size_t *dropped_select)
{
    mm_atomsel *s = NULL;
    mm_selection *sel = NULL;
    mm_policy p;
    mm_policy_default(&p);
    p.allow_empty = 1;
    if (text && mm_atomsel_compile(text, &s, NULL))
        return (size_t)-1;
    p.select = s;
    size_t n = mm_select(mol, &p, &sel, NULL) ? (size_t)-1 : sel->n;
    if (dropped_select && sel)
        *dropped_select = sel->dropped_select;
    mm_selection_free(sel);
    mm_atomsel_free(s);
    return n;
}

static void test_policy(void)
{
    size_t ds = 0;
    CHECK_INT(kept(NULL, NULL), NA - 2);          /* no water, no hydrogen */
    CHECK_INT(kept("all", &ds), NA - 2);
    CHECK_INT(ds, 0);
    CHECK_INT(kept("protein", &ds), 7);           /* ALA N CA CB, 56, 56A, 56B, 57; not H */
    CHECK_INT(ds, 3);                             /* P, C4', FE */
    CHECK_INT(kept("water", NULL), 1);
    CHECK_INT(kept("resname HOH", NULL), 1);
    CHECK_INT(kept("not water", NULL), NA - 2);
    CHECK_INT(kept("hydrogen", NULL), 1);
    CHECK_INT(kept("element H", NULL), 1);
    CHECK_INT(kept("resid 1", NULL), 3);
    CHECK_INT(kept("name H", NULL), 0);           /* names do not lift the default */
}

static void test_text(void)
{
    mm_atomsel *s;
    CHECK_INT(mm_atomsel_compile("chain A and water", &s, NULL), MM_OK);
    CHECK_STR(mm_atomsel_text(s), "chain A and water");
    CHECK(mm_atomsel_mentions(s, MM_ATOMSEL_WATER));
    CHECK(!mm_atomsel_mentions(s, MM_ATOMSEL_HYDROGEN));
    unsigned char mask[2];
    CHECK_INT(mm_atomsel_eval(s, mol, NA - 1, 2, mask, NULL), MM_EINVAL);
    mm_atomsel_free(s);
    mm_atomsel_free(NULL);
}

int main(void)
{
    mol = molecule();
    CHECK(mol != NULL);
    if (!mol)
        return check_report();
    RUN(test_precedence);
    RUN(test_values);
    RUN(test_flags);
    RUN(test_within);
    RUN(test_errors);
    RUN(test_policy);
    RUN(test_text);
    mm_mol_free(mol);
    return check_report();
}
