/* formats/lines.h — a line reader over plain or gzip-compressed files.
 *
 * Opens a path ("-" is standard input) through zlib, which reads plain and
 * gzip data alike, and hands out one line at a time without its line ending
 * (LF or CRLF).  The returned line is owned by the reader and valid until
 * the next call; callers never modify it.  A directory, a missing file, a
 * broken gzip stream, NUL bytes in text and a line longer than MM_LINES_MAX
 * are reported as errors that name the file and line.  A UTF-8 byte-order
 * mark at the start is skipped.  The input is read once, front to back, so
 * pipes and FIFOs work like files.
 */
#ifndef MM_FORMATS_LINES_H
#define MM_FORMATS_LINES_H

#include <stddef.h>

#include "core/api.h"
#include "core/err.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct mm_lines mm_lines;

/* The longest line accepted (bytes, without its line ending): no PDB, XYZ or
 * list line comes near it, and it bounds the memory a hostile file (say a
 * gzip member expanding to one 4 GiB line) can make us take. */
#define MM_LINES_MAX (1 << 20)

/* Opens path ("-": standard input).  *out is the caller's, set only on
 * success (mm_lines_close).  Errors: MM_EIO, MM_ENOMEM. */
MM_API int mm_lines_open(const char *path, mm_lines **out, mm_err *err);

/* Lends the start of the unread input (up to 32 KiB, after any BOM) without
 * consuming it, for sniffing the format; valid until the next call. */
MM_API int mm_lines_peek(mm_lines *r, const char **data, size_t *len, mm_err *err);

/* Sets *line and *len to the next line and returns MM_OK; returns MM_EEMPTY
 * at the end of the input (err untouched) and another status on error. */
MM_API int mm_lines_next(mm_lines *r, const char **line, size_t *len, mm_err *err);

/* 1-based number of the line last returned. */
MM_API size_t mm_lines_number(const mm_lines *r);

/* The name used in messages (the path, or "-"). */
MM_API const char *mm_lines_name(const mm_lines *r);

/* Releases the reader and closes its file (not standard input); accepts NULL. */
MM_API void mm_lines_close(mm_lines *r);

#ifdef __cplusplus
}
#endif

#endif
