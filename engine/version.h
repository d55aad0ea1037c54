#pragma once
// The program's version: "0.1.0 (<git describe>)", fixed when the build was configured.

namespace skystop {

const char* Version();

}  // namespace skystop
