/* core/version.h — the version of the molmorph library and its headers.
 *
 * The macros give the version of the headers a program was compiled
 * with; mm_version() that of the library it runs with (they differ when a
 * program meets another libmolmorph.so.0 at run time).  The Makefile reads
 * the three numbers below for the shared library's file name and soname
 * (libmolmorph.so.MAJOR) and for molmorph.pc.
 */
#ifndef MM_CORE_VERSION_H
#define MM_CORE_VERSION_H

#include "core/api.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MM_VERSION_MAJOR 0
#define MM_VERSION_MINOR 1
#define MM_VERSION_PATCH 0
#define MM_VERSION_STRING "0.1.0"

/* The library's version, "MAJOR.MINOR.PATCH": a static string, never
 * freed. */
MM_API const char *mm_version(void);

#ifdef __cplusplus
}
#endif

#endif
