/* core/api.h — MM_API, the mark of a function that libmolmorph.so exports.
 *
 * The library is built with -fvisibility=hidden (and a version script that
 * keeps only mm_* symbols), so a function is part of the shared library's
 * interface only when its declaration in a public header starts with
 * MM_API.  Internal functions (those of core/match_impl.h, core/ballgrid.h,
 * core/ballvol.h) stay callable between the library's own files and from
 * programs that link libmolmorph.a, but not from outside the .so.
 * See HACKING.md, "Public API".
 */
#ifndef MM_CORE_API_H
#define MM_CORE_API_H

#include "core/api.h"

#if defined(__GNUC__) || defined(__clang__)
#define MM_API __attribute__((visibility("default")))
#else
#define MM_API
#endif

#endif
