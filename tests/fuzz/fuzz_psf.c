/* libFuzzer target for the PSF reader, through a memory file (so zlib and
 * the line reader run as for a real path): the atoms, masses and bonds are
 * read as the topology of a trajectory, and the atom policy runs on them. */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>

#include "core/select.h"
#include "formats/read.h"
#include "memfile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    int fd = fuzz_memfile(data, size, path);
    if (fd < 0)
        return 0;
    mm_mol *m = NULL;
    mm_err err;
    if (mm_read_topology(path, "psf", &m, &err) == MM_OK) {
        mm_policy p;
        mm_selection *s = NULL;
        mm_policy_default(&p);
        if (mm_select(m, &p, &s, &err) == MM_OK)
            mm_selection_free(s);
        mm_mol_free(m);
    }
    close(fd);
    return 0;
}
