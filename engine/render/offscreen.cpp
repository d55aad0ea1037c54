#include "engine/render/offscreen.h"

#include "engine/errors.h"
#include "engine/render/image_io.h"
#include "engine/render/osmesa_context.h"

#include <string>

namespace skystop::render {

OffscreenRenderer::OffscreenRenderer(int width, int height, const GlRendererOptions& options)
    : width_(width), height_(height) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw InputError("offscreen: image size " + std::to_string(width) + "x" + std::to_string(height) +
                     " out of range 1..16384");
  ctx_ = std::make_unique<OsMesaContext>(width, height);
  renderer_.Init(&OsMesaContext::GetProcAddress, options);
  rgb_.assign(static_cast<size_t>(width) * height * 3, 0);
}

OffscreenRenderer::~OffscreenRenderer() {
  if (ctx_) {
    ctx_->MakeCurrent();
    renderer_.Shutdown();
  }
}

const std::vector<uint8_t>& OffscreenRenderer::Render(const Scene& scene) {
  ctx_->MakeCurrent();
  renderer_.Render(scene, width_, height_, 0);
  renderer_.ReadRgb(width_, height_, rgb_.data(), 0);
  return rgb_;
}

void OffscreenRenderer::SavePng(const std::string& path) const {
  WritePng(path, width_, height_, rgb_.data());
}

}  // namespace skystop::render
