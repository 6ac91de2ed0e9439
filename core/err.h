/* core/err.h — status codes and the caller-owned error record.
 *
 * Every library function that can fail returns an int status (MM_OK on
 * success) and, on failure, fills an mm_err that the caller owns (usually on
 * the stack).  The message names the file, line and field where that makes
 * sense ("file.pdb:12: x coordinate 'abc' is not a number").  Library code
 * never prints and never exits; the CLI decides what to do with the message.
 */
#ifndef MM_CORE_ERR_H
#define MM_CORE_ERR_H

#include "core/api.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
    MM_OK = 0,
    MM_EIO,        /* a file could not be opened, read or written */
    MM_EPARSE,     /* the input is malformed */
    MM_EINVAL,     /* an argument or option is out of range */
    MM_ENOMEM,     /* an allocation failed */
    MM_EEMPTY,     /* the input holds nothing usable (no atoms, no frames) */
    MM_EUNSUP,     /* a valid input that this build cannot handle */
    MM_EINTERNAL   /* a bug or an exception from a library we call */
};

#define MM_ERR_MSG 1024

typedef struct mm_err {
    int code;              /* the status that was returned with the message */
    char msg[MM_ERR_MSG];  /* NUL-terminated, one line, no trailing newline */
} mm_err;

/* Records code and a printf-style message in err (which may be NULL) and
 * returns code, so a failing path can say `return mm_err_set(err, ...)`. */
MM_API int mm_err_set(mm_err *err, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Clears err to MM_OK with an empty message; err may be NULL. */
MM_API void mm_err_clear(mm_err *err);

/* A short English name for a status code ("parse error", ...). */
MM_API const char *mm_err_name(int code);

#ifdef __cplusplus
}
#endif

#endif
