/* The library's version (core/version.h). */
#include "core/version.h"

const char *mm_version(void)
{
    return MM_VERSION_STRING;
}
