/* viz/palette.c — colour tables; see viz/palette.h. */
#include "viz/palette.h"

#include <ctype.h>
#include <string.h>

typedef struct element_colour {
    int z;
    char symbol[3];
    unsigned int rgb; /* 0xRRGGBB */
} element_colour;

/* Jmol's CPK colours (the Blue Obelisk element colours) for the elements a
 * structure file plausibly holds. */
static const element_colour elements[] = {
    {1, "H", 0xFFFFFF},   {2, "He", 0xD9FFFF},  {3, "Li", 0xCC80FF},
    {4, "Be", 0xC2FF00},  {5, "B", 0xFFB5B5},   {6, "C", 0x909090},
    {7, "N", 0x3050F8},   {8, "O", 0xFF0D0D},   {9, "F", 0x90E050},
    {10, "Ne", 0xB3E3F5}, {11, "Na", 0xAB5CF2}, {12, "Mg", 0x8AFF00},
    {13, "Al", 0xBFA6A6}, {14, "Si", 0xF0C8A0}, {15, "P", 0xFF8000},
    {16, "S", 0xFFFF30},  {17, "Cl", 0x1FF01F}, {18, "Ar", 0x80D1E3},
    {19, "K", 0x8F40D4},  {20, "Ca", 0x3DFF00}, {21, "Sc", 0xE6E6E6},
    {22, "Ti", 0xBFC2C7}, {23, "V", 0xA6A6AB},  {24, "Cr", 0x8A99C7},
    {25, "Mn", 0x9C7AC7}, {26, "Fe", 0xE06633}, {27, "Co", 0xF090A0},
    {28, "Ni", 0x50D050}, {29, "Cu", 0xC88033}, {30, "Zn", 0x7D80B0},
    {31, "Ga", 0xC28F8F}, {32, "Ge", 0x668F8F}, {33, "As", 0xBD80E3},
    {34, "Se", 0xFFA100}, {35, "Br", 0xA62929}, {36, "Kr", 0x5CB8D1},
    {37, "Rb", 0x702EB0}, {38, "Sr", 0x00FF00}, {39, "Y", 0x94FFFF},
    {40, "Zr", 0x94E0E0}, {41, "Nb", 0x73C2C9}, {42, "Mo", 0x54B5B5},
    {43, "Tc", 0x3B9E9E}, {44, "Ru", 0x248F8F}, {45, "Rh", 0x0A7D8C},
    {46, "Pd", 0x006985}, {47, "Ag", 0xC0C0C0}, {48, "Cd", 0xFFD98F},
    {49, "In", 0xA67573}, {50, "Sn", 0x668080}, {51, "Sb", 0x9E63B5},
    {52, "Te", 0xD47A00}, {53, "I", 0x940094},  {54, "Xe", 0x429EB0},
    {55, "Cs", 0x57178F}, {56, "Ba", 0x00C900}, {74, "W", 0x2194D6},
    {77, "Ir", 0x175487}, {78, "Pt", 0xD0D0E0}, {79, "Au", 0xFFD123},
    {80, "Hg", 0xB8B8D0}, {81, "Tl", 0xA6544D}, {82, "Pb", 0x575961},
    {83, "Bi", 0x9E4FB5}, {92, "U", 0x008FFF},
};

static const unsigned int unknown_element = 0xFF1493;

/* Kelly (1965), "Twenty-two colors of maximum contrast", without white and
 * black, in his order: each colour contrasts with the one before it. */
static const unsigned int kelly[20] = {
    0xF3C300, 0x875692, 0xF38400, 0xA1CAF1, 0xBE0032, 0xC2B280, 0x848482,
    0x008856, 0xE68FAC, 0x0067A5, 0xF99379, 0x604E97, 0xF6A600, 0xB3446C,
    0xDCD300, 0x882D17, 0x8DB600, 0x654522, 0xE25822, 0x2B3D26,
};

/* Soft, mutually distinct chain colours (light enough for CPK-free views). */
static const unsigned int chains[12] = {
    0x8DB6E8, 0xF2A46B, 0x9AD48E, 0xE88D9E, 0xC3A5E0, 0xE8D37A,
    0x7FD1CB, 0xD9A98B, 0xB0B8C8, 0xA7D56A, 0xF0B3D9, 0x8FA3F2,
};

/* viridis at 0, 1/4, 1/2, 3/4, 1. */
static const unsigned int ramp[5] = {
    0x440154, 0x3B528B, 0x21908C, 0x5DC863, 0xFDE725,
};

static const unsigned int void_highlight = 0xFF1FC8;

static void unpack(unsigned int v, unsigned char rgb[3])
{
    rgb[0] = (unsigned char)((v >> 16) & 0xFF);
    rgb[1] = (unsigned char)((v >> 8) & 0xFF);
    rgb[2] = (unsigned char)(v & 0xFF);
}

int mm_palette_element(const char *symbol, unsigned char rgb[3])
{
    char key[3] = {0, 0, 0};
    size_t k = 0;
    for (const char *p = symbol; p && *p && k < 3; p++) {
        if (isspace((unsigned char)*p))
            continue;
        if (!isalpha((unsigned char)*p) || k == 2) {
            k = 3; /* too long or not a symbol */
            break;
        }
        key[k] = (char)(k == 0 ? toupper((unsigned char)*p)
                               : tolower((unsigned char)*p));
        k++;
    }
    if (k >= 1 && k <= 2) {
        for (size_t i = 0; i < sizeof elements / sizeof elements[0]; i++) {
            if (strcmp(elements[i].symbol, key) == 0) {
                unpack(elements[i].rgb, rgb);
                return 1;
            }
        }
    }
    unpack(unknown_element, rgb);
    return 0;
}

int mm_palette_element_z(int z, unsigned char rgb[3])
{
    for (size_t i = 0; i < sizeof elements / sizeof elements[0]; i++) {
        if (elements[i].z == z) {
            unpack(elements[i].rgb, rgb);
            return 1;
        }
    }
    unpack(unknown_element, rgb);
    return 0;
}

void mm_palette_chain(char chain_id, unsigned char rgb[3])
{
    unsigned char c = (unsigned char)chain_id;
    size_t i;
    if (c >= 'A' && c <= 'Z')
        i = (size_t)(c - 'A');
    else if (c >= 'a' && c <= 'z')
        i = (size_t)(c - 'a') + 26;
    else if (c >= '0' && c <= '9')
        i = (size_t)(c - '0') + 52;
    else
        i = c;
    unpack(chains[i % 12], rgb);
}

void mm_palette_category(size_t i, unsigned char rgb[3])
{
    /* Round 0 is Kelly's table; later rounds darken, lighten, then darken
     * more, which keeps consecutive colours at least 18 CIELAB units apart
     * (Kelly's own neighbours are at least 32 apart). */
    static const double mix[4] = {0.0, 0.3, 0.3, 0.5};
    static const int toward[4] = {0, 0, 255, 0};
    size_t round = (i / 20) % 4;
    unpack(kelly[i % 20], rgb);
    for (int c = 0; c < 3; c++) {
        double v = rgb[c] + mix[round] * (toward[round] - rgb[c]);
        rgb[c] = (unsigned char)(v + 0.5);
    }
}

void mm_palette_level(int level, int n_levels, unsigned char rgb[3])
{
    double t = 0.0;
    if (n_levels > 1) {
        if (level < 0)
            level = 0;
        if (level > n_levels - 1)
            level = n_levels - 1;
        t = (double)level / (double)(n_levels - 1);
    }
    double pos = t * 4.0;
    int k = (int)pos;
    if (k > 3)
        k = 3;
    double f = pos - k;
    unsigned char a[3], b[3];
    unpack(ramp[k], a);
    unpack(ramp[k + 1], b);
    for (int c = 0; c < 3; c++)
        rgb[c] = (unsigned char)(a[c] + f * (b[c] - a[c]) + 0.5);
}

void mm_palette_void(unsigned char rgb[3])
{
    unpack(void_highlight, rgb);
}

void mm_palette_rainbow(double t, unsigned char rgb[3])
{
    /* Hue from 240° (blue) down to 0° (red) at full saturation, value 0.9
     * (pure primaries are harsh under the headlight). */
    if (!(t >= 0.0))
        t = 0.0;
    if (t > 1.0)
        t = 1.0;
    double h = (1.0 - t) * 4.0, v = 0.9;
    int k = (int)h;
    if (k > 3)
        k = 3;
    double f = h - k, c[3];
    switch (k) {
    case 0: c[0] = 1, c[1] = f, c[2] = 0; break;         /* red -> yellow */
    case 1: c[0] = 1 - f, c[1] = 1, c[2] = 0; break;     /* yellow -> green */
    case 2: c[0] = 0, c[1] = 1, c[2] = f; break;         /* green -> cyan */
    default: c[0] = 0, c[1] = 1 - f, c[2] = 1; break;    /* cyan -> blue */
    }
    for (int i = 0; i < 3; i++)
        rgb[i] = (unsigned char)(c[i] * v * 255.0 + 0.5);
}
