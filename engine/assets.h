#pragma once
// Where the asset files live (parameter files, built-in pilots, shaders, gamepad map): the
// environment variable SKYSTOP_ASSETS when set and non-empty, else the source tree's assets/
// (the compile definition SKYSTOP_ASSETS_DIR). The one resolver; every command honours it.

#include <string>

namespace skystop {

std::string AssetsDir();
/// AssetsDir() + "/" + relative.
std::string AssetPath(const std::string& relative);

}  // namespace skystop
