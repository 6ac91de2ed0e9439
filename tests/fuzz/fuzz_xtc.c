/* libFuzzer target for the XTC reader: the one-pass frame index, the
 * compressed-frame decoder and seeking (last frame first), through a memory file. */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "memfile.h"
#include "formats/xtc.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    int fd = fuzz_memfile(data, size, path);
    if (fd < 0)
        return 0;
    mm_xtc *x;
    mm_err err;
    if (mm_xtc_open(path, &x, &err) == MM_OK) {
        size_t n = mm_xtc_natoms(x), nf = mm_xtc_nframes(x);
        double *xyz = n < (1u << 20) ? malloc(3 * n * sizeof *xyz) : NULL;
        mm_traj_meta meta;
        for (size_t k = 0; xyz && k < nf && k < 64; k++)
            mm_xtc_read_frame(x, nf - 1 - k, xyz, &meta, &err);
        free(xyz);
        mm_xtc_close(x);
    }
    close(fd);
    return 0;
}
