/* libFuzzer target for the TRR reader: the one-pass frame index over
 * single- and double-precision headers, and every block of each frame,
 * through a memory file. */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "memfile.h"
#include "formats/trr.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    int fd = fuzz_memfile(data, size, path);
    if (fd < 0)
        return 0;
    mm_trr *x;
    mm_err err;
    if (mm_trr_open(path, &x, &err) == MM_OK) {
        size_t n = mm_trr_natoms(x), nf = mm_trr_nframes(x);
        double *xyz = n < (1u << 20) ? malloc(3 * n * sizeof *xyz) : NULL;
        double *v = n < (1u << 20) ? malloc(3 * n * sizeof *v) : NULL;
        mm_traj_meta meta;
        for (size_t k = 0; xyz && v && k < nf && k < 64; k++) {
            int fl = mm_trr_frame_flags(x, k);
            mm_trr_read_frame(x, k, fl & MM_TRR_X ? xyz : NULL, fl & MM_TRR_V ? v : NULL,
                              fl & MM_TRR_F ? xyz : NULL, &meta, &err);
        }
        free(xyz);
        free(v);
        mm_trr_close(x);
    }
    close(fd);
    return 0;
}
