/* core/clock.h — the one wall clock the library and its front ends use for
 * the timings they report (match and morph phases, the Xvfb start-up
 * timeout).  Timings are for humans and benchmarks only: no output that
 * must be byte-identical depends on them. */
#ifndef MM_CORE_CLOCK_H
#define MM_CORE_CLOCK_H

#include "core/api.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Seconds on CLOCK_MONOTONIC from an arbitrary origin: only differences
 * mean anything.  Never fails. */
MM_API double mm_clock_now(void);

#ifdef __cplusplus
}
#endif

#endif
