#include "engine/version.h"

#ifndef SKYSTOP_VERSION_STRING
#define SKYSTOP_VERSION_STRING "unknown"
#endif

namespace skystop {

const char* Version() { return SKYSTOP_VERSION_STRING; }

}  // namespace skystop
