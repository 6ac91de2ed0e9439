/* libFuzzer target for the GROMACS .gro reader: the input goes through a
 * memory file so the real path-based code (zlib included) runs; every frame
 * is read with its box and time, the content sniffer sees the same bytes,
 * and the first model goes through the atom policy and the spheres. */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "core/select.h"
#include "formats/gro.h"
#include "formats/lines.h"
#include "formats/read.h"
#include "memfile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    int fd = fuzz_memfile(data, size, path);
    if (fd < 0)
        return 0;
    mm_gro_sniff((const char *)data, size);
    mm_lines *r = NULL;
    mm_mol *m = NULL;
    mm_gro_frame *fr = NULL;
    mm_err err;
    if (mm_lines_open(path, &r, &err) == MM_OK && mm_gro_read_lines(r, &m, &fr, &err) == MM_OK) {
        mm_policy p;
        mm_selection *s = NULL;
        mm_spheres *sp = NULL;
        mm_policy_default(&p);
        if (mm_select(m, &p, &s, &err) == MM_OK)
            mm_select_spheres(m, s, 1.4, &sp, NULL, 0, &err);
        mm_spheres_free(sp);
        mm_selection_free(s);
    }
    mm_lines_close(r);
    mm_mol_free(m);
    free(fr);
    /* The format table and sniffers on the same bytes, with no format. */
    m = NULL;
    if (mm_read(path, NULL, &m, &err) == MM_OK)
        mm_mol_free(m);
    close(fd);
    return 0;
}
