// core/guard.hpp — what every C++ adapter (core/alpha.cpp, viz/*.cpp)
// shares: running a body that may throw and turning any exception into a
// status code and a message, so that no exception crosses their C headers.
// std::bad_alloc becomes MM_ENOMEM, like a failed malloc in the C code.
#ifndef MM_CORE_GUARD_HPP
#define MM_CORE_GUARD_HPP

#include <exception>
#include <new>

#include "core/err.h"

namespace mm_core {

template <class F>
int guarded(mm_err *err, const char *what, F &&f)
{
    try {
        return f();
    } catch (const std::bad_alloc &) {
        return mm_err_set(err, MM_ENOMEM, "%s: out of memory", what);
    } catch (const std::exception &e) {
        return mm_err_set(err, MM_EINTERNAL, "%s: %s", what, e.what());
    } catch (...) {
        return mm_err_set(err, MM_EINTERNAL, "%s: unknown exception", what);
    }
}

}  // namespace mm_core

#endif
