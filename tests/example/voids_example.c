/* An example program of the molmorph library, built by tests/test_install.py
 * against the installed tree, once as C11 and once as C++17:
 *   cc voids_example.c $(pkg-config --cflags --libs molmorph)
 * Prints the Betti numbers and voids of the atom spheres of FILE (default
 * atom policy, no probe), one line per void: volume (Å³), area (Å²),
 * clearance (Å), number of lining spheres. */
#include <stdio.h>

#include <molmorph.h>

int main(int argc, char **argv)
{
    mm_err err;
    mm_mol *mol = NULL;
    mm_selection *sel = NULL;
    mm_spheres *sph = NULL;
    mm_alpha *shape = NULL;
    mm_topology *topo = NULL;
    mm_voids *voids = NULL;
    mm_policy policy;
    int rc;
    if (argc != 2) {
        fprintf(stderr, "usage: voids_example FILE\n");
        return 1;
    }
    mm_policy_default(&policy);
    if ((rc = mm_read(argv[1], NULL, &mol, &err)) || (rc = mm_select(mol, &policy, &sel, &err)) ||
        (rc = mm_select_spheres(mol, sel, policy.probe, &sph, NULL, 0, &err)) ||
        (rc = mm_alpha_create(sph->n, sph->xyz, sph->r, &shape, &err)) ||
        (rc = mm_topology_compute(shape, &topo, &err)) ||
        (rc = mm_voids_compute(shape, topo, &voids, &err)))
        goto fail;
    printf("version %s %s\n", MM_VERSION_STRING, mm_version());
    printf("spheres %zu\n", sph->n);
    printf("betti %ld %ld %ld\n", topo->beta0, topo->beta1, topo->beta2);
    for (size_t k = 0; k < voids->n; k++)
        printf("void %zu %.8g %.8g %.8g %zu\n", k, voids->voids[k].volume, voids->voids[k].area,
               voids->voids[k].clearance, voids->voids[k].n_lining);
fail:
    if (rc)
        fprintf(stderr, "voids_example: %s (%s)\n", err.msg, mm_err_name(rc));
    mm_voids_free(voids);
    mm_topology_free(topo);
    mm_alpha_free(shape);
    mm_spheres_free(sph);
    mm_selection_free(sel);
    mm_mol_free(mol);
    return rc ? 2 : 0;
}
