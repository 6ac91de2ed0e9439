/* core/elements.h — the periodic table as far as molmorph needs it:
 * canonical symbols, atomic numbers and Bondi (1964) van der Waals radii.
 * All data are static constants; nothing here allocates.
 */
#ifndef MM_CORE_ELEMENTS_H
#define MM_CORE_ELEMENTS_H

#include "core/api.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MM_DEFAULT_RADIUS 1.80

/* Atomic number of a symbol in any letter case ("FE", "fe", "Fe"), D and T
 * counting as hydrogen; 0 when it names no element. */
MM_API int mm_element_number(const char *symbol);

/* Canonical symbol ("Fe") of atomic number z, or "X" when out of range. */
MM_API const char *mm_element_symbol(int z);

/* Bondi radius in Å of atomic number z, or 0 when Bondi gives none. */
MM_API double mm_element_bondi(int z);

/* Covalent radius in Å (Cordero et al. 2008) of the elements that form
 * covalent bonds in biomolecules and ligands, 0 for the others (metals,
 * noble gases), which bond inference leaves alone. */
MM_API double mm_element_covalent(int z);

#ifdef __cplusplus
}
#endif

#endif
