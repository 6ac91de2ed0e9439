#include "molmorph/morph_cli.h"

#include <string.h>

void mm_cli_side_free(mm_cli_side *s)
{
    mm_spheres_free(s->sph);
    mm_selection_free(s->sel);
    mm_mol_free(s->mol);
    memset(s, 0, sizeof *s);
}

mm_match_input mm_cli_side_input(const mm_cli_side *s)
{
    mm_match_input in = {s->mol, s->sel, s->sph, NULL};
    return in;
}
