/* viz/palette.h — colour tables for rendering.
 *
 * Every function writes an 8-bit RGB triple into a caller-provided
 * unsigned char[3] and never fails; the tables are static const, so the same
 * input always gives the same colour.
 *
 *  - element colours: Jmol's CPK scheme (carbon grey, oxygen red, nitrogen
 *    blue, ...), unknown elements deep pink;
 *  - chain colours: one soft colour per chain identifier;
 *  - categorical colours for matched pairs: index -> colour, built on Kelly's
 *    22 colours of maximum contrast so that consecutive indices (neighbours
 *    along a chain, in a legend) always get clearly different colours;
 *  - level colours: a perceptually ordered ramp (viridis anchors) from level 0
 *    (atoms) to the root of a hierarchy;
 *  - the void highlight colour, chosen to stand out against CPK colours.
 */
#ifndef MM_VIZ_PALETTE_H
#define MM_VIZ_PALETTE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Opacity suggested for void pseudo-spheres drawn over atoms. */
#define MM_PALETTE_VOID_OPACITY 0.55

/* CPK colour of an element symbol ("C", "Fe", "FE", " O"; case and blanks are
 * ignored).  Returns 1 when the element is in the table, 0 when rgb got the
 * fallback colour. */
int mm_palette_element(const char *symbol, unsigned char rgb[3]);

/* CPK colour by atomic number (1..118); 0 with the fallback when unknown. */
int mm_palette_element_z(int z, unsigned char rgb[3]);

/* Colour of a PDB chain identifier (A-Z, a-z, 0-9; anything else maps too). */
void mm_palette_chain(char chain_id, unsigned char rgb[3]);

/* Categorical colour number i (any i; the first 20 are Kelly's colours, later
 * rounds are darker or lighter variants in the same order; colours i and i+1
 * are always at least 18 CIELAB units apart). */
void mm_palette_category(size_t i, unsigned char rgb[3]);

/* Colour of hierarchy level `level` out of n_levels (0 = atoms, dark purple;
 * n_levels-1 = root, yellow).  Out-of-range levels are clamped. */
void mm_palette_level(int level, int n_levels, unsigned char rgb[3]);

/* Rainbow colour at t in [0, 1] (clamped): blue at 0 (a chain's first
 * residue), through cyan, green and yellow, to red at 1 (its last). */
void mm_palette_rainbow(double t, unsigned char rgb[3]);

/* The void highlight colour. */
void mm_palette_void(unsigned char rgb[3]);

#ifdef __cplusplus
}
#endif

#endif
