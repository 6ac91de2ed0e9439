/* formats/xdr.h — what the XTC and TRR readers share: big-endian (XDR)
 * words and opening a binary trajectory file.  Internal to the library
 * (not installed, not in core/molmorph.h). */
#ifndef MM_FORMATS_XDR_H
#define MM_FORMATS_XDR_H

#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/types.h>

#include "core/err.h"

static inline uint32_t mm_xdr_u32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static inline int32_t mm_xdr_i32(const unsigned char *p)
{
    uint32_t u = mm_xdr_u32(p);
    int32_t v;
    memcpy(&v, &u, 4);
    return v;
}

/* Opens path for reading into *f (the caller's, fclose) and gives its
 * size; a directory or an unreadable file is refused (MM_EIO). */
int mm_xdr_open(const char *path, FILE **f, off_t *size, mm_err *err);

#endif
