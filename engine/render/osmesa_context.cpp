#include "engine/render/osmesa_context.h"

#include <GL/osmesa.h>

#include <stdexcept>
#include <string>

namespace skystop::render {

OsMesaContext::OsMesaContext(int width, int height)
    : width_(width), height_(height), buffer_(static_cast<size_t>(width) * height * 4) {
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA,
                         OSMESA_DEPTH_BITS, 24,
                         OSMESA_STENCIL_BITS, 0,
                         OSMESA_ACCUM_BITS, 0,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3,
                         OSMESA_CONTEXT_MINOR_VERSION, 3,
                         0};
  OSMesaContext c = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!c) throw std::runtime_error("offscreen: OSMesaCreateContextAttribs failed (need GL 3.3 core)");
  ctx_ = c;
  MakeCurrent();
}

OsMesaContext::~OsMesaContext() {
  if (ctx_) OSMesaDestroyContext(static_cast<OSMesaContext>(ctx_));
}

void OsMesaContext::MakeCurrent() {
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(ctx_), buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
    throw std::runtime_error("offscreen: OSMesaMakeCurrent failed");
}

void* OsMesaContext::GetProcAddress(const char* name) {
  return reinterpret_cast<void*>(OSMesaGetProcAddress(name));
}

}  // namespace skystop::render
