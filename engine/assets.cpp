#include "engine/assets.h"

#include <cstdlib>

#ifndef SKYSTOP_ASSETS_DIR
#define SKYSTOP_ASSETS_DIR "assets"
#endif

namespace skystop {

std::string AssetsDir() {
  if (const char* e = std::getenv("SKYSTOP_ASSETS"); e != nullptr && *e != '\0') return e;
  return SKYSTOP_ASSETS_DIR;
}

std::string AssetPath(const std::string& relative) { return AssetsDir() + "/" + relative; }

}  // namespace skystop
