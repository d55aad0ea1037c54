#pragma once
// A thin, opaque wrapper around an OSMesa context (Mesa llvmpipe, software, no display).
// <GL/osmesa.h> drags in the legacy <GL/gl.h>, which clashes with glad, so it is included
// only by osmesa_context.cpp.

#include <cstdint>
#include <memory>
#include <vector>

namespace skystop::render {

/// An OSMesa GL 3.3 core context rendering into its own RGBA buffer (rows bottom-up).
class OsMesaContext {
 public:
  /// Throws std::runtime_error if no core 3.3 context can be created.
  OsMesaContext(int width, int height);
  ~OsMesaContext();
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  /// Makes this context current on the calling thread.
  void MakeCurrent();
  /// OSMesaGetProcAddress, in the GlProcLoader shape.
  static void* GetProcAddress(const char* name);

 private:
  void* ctx_ = nullptr;
  int width_, height_;
  std::vector<uint8_t> buffer_;
};

}  // namespace skystop::render
