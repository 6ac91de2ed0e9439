// viz/guard.hpp — the viz adapters' name for the shared exception guard,
// which lives in core/guard.hpp so that core/alpha.cpp uses the same one.
#ifndef MM_VIZ_GUARD_HPP
#define MM_VIZ_GUARD_HPP

#include "core/guard.hpp"

namespace mm_viz {
using mm_core::guarded;
}  // namespace mm_viz

#endif
