/* Bonds: the empty cases (no atoms, atoms without any bond, CONECT records
 * but no selected atom) return no bonds and no error; under SAN=1 they
 * prove no NULL array reaches qsort (UBSan aborts the test if it does). */
#include "check.h"
#include "core/bonds.h"
#include "core/build.h"

static void test_empty(void)
{
    mm_mol *m;
    mm_err err;
    CHECK(mm_build_polyala(2, -57, -47, &m, &err) == MM_OK);
    CHECK(mm_mol_add_conect(m, m->atoms[0].serial, m->atoms[1].serial, &err) == MM_OK);
    mm_bond *b = (mm_bond *)&b;
    size_t nb = 99, idx[2] = {0, 0};
    CHECK(mm_bonds_infer(m, idx, 0, NULL, &b, &nb, &err) == MM_OK);
    CHECK_INT(nb, 0);
    free(b);
    /* One atom: nothing to bond, nothing to sort. */
    nb = 99;
    CHECK(mm_bonds_infer(m, idx, 1, NULL, &b, &nb, &err) == MM_OK);
    CHECK_INT(nb, 0);
    free(b);
    /* The CONECT pair itself: one covalent bond (distance and CONECT agree). */
    idx[1] = 1;
    CHECK(mm_bonds_infer(m, idx, 2, NULL, &b, &nb, &err) == MM_OK);
    CHECK_INT(nb, 1);
    CHECK(nb == 1 && b[0].i == 0 && b[0].j == 1);
    free(b);
    mm_mol_free(m);
}

int main(void)
{
    RUN(test_empty);
    return check_report();
}
