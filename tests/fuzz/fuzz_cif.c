/* libFuzzer target for the mmCIF reader (formats/cif.cpp, gemmi's parser)
 * and writer: each input is read with author and with label ids, and what
 * reads is written back as mmCIF and read again, which must succeed — the
 * writer's quoting has to survive every id the reader lets through. */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "core/select.h"
#include "formats/cif.h"
#include "formats/read.h"
#include "memfile.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Writes m as mmCIF and reads it back; aborts when the copy does not read
 * or has another number of atoms. */
static void round_trip(const mm_mol *m)
{
    char *buf = NULL;
    size_t len = 0;
    mm_err err;
    FILE *f = open_memstream(&buf, &len);
    if (!f)
        return;
    int rc = mm_cif_write(f, "fuzz", m->atoms, m->natoms, NULL, NULL, 1, &err);
    fclose(f);
    if (rc == MM_OK) {
        char path[64];
        int fd = fuzz_memfile((const uint8_t *)buf, len, path);
        mm_mol *back = NULL;
        if (fd >= 0) {
            if (mm_read(path, "cif", &back, &err) != MM_OK) {
                fprintf(stderr, "round trip failed: %s\n", err.msg);
                abort();
            }
            if (back->natoms != m->models[0].count)
                abort();
            mm_mol_free(back);
            close(fd);
        }
    }
    free(buf);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    int fd = fuzz_memfile(data, size, path);
    if (fd < 0)
        return 0;
    static const char *const formats[2] = {"cif", "cif+label"};
    for (int k = 0; k < 2; k++) {
        mm_mol *m = NULL;
        mm_err err;
        if (mm_read(path, formats[k], &m, &err) != MM_OK)
            continue;
        mm_policy p;
        mm_selection *s = NULL;
        mm_policy_default(&p);
        p.allow_empty = 1;
        mm_select(m, &p, &s, &err);
        mm_selection_free(s);
        /* The writer takes one model's atoms; model 1 is m->atoms' start. */
        mm_mol one = *m;
        one.natoms = m->models[0].count;
        round_trip(&one);
        mm_mol_free(m);
    }
    close(fd);
    return 0;
}
