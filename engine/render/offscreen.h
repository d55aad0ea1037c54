#pragma once
// Renders Scenes without a display: an OSMesa context plus the one GlRenderer. Frames come
// back as RGB rows top-down, ready for a PNG or the VideoWriter.

#include "engine/render/gl_renderer.h"
#include "engine/render/scene.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace skystop::render {

class OsMesaContext;

/// An offscreen GL context of a fixed size with its renderer.
class OffscreenRenderer {
 public:
  /// Creates the context and initialises the renderer. Throws InputError for a size outside
  /// 1..16384, std::runtime_error if GL or the shaders fail.
  OffscreenRenderer(int width, int height, const GlRendererOptions& options = {});
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  /// Draws `scene` and returns the frame (width*height*3 bytes, RGB, rows top-down). The
  /// reference stays valid until the next Render.
  const std::vector<uint8_t>& Render(const Scene& scene);
  /// The last rendered frame.
  const std::vector<uint8_t>& rgb() const { return rgb_; }
  /// Writes the last frame as a PNG, whole or not at all (WritePng: throws on failure).
  void SavePng(const std::string& path) const;
  /// "llvmpipe ... / 4.5 (Core Profile) Mesa ...".
  std::string Description() const { return renderer_.Description(); }

 private:
  int width_, height_;
  std::unique_ptr<OsMesaContext> ctx_;
  GlRenderer renderer_;
  std::vector<uint8_t> rgb_;
};

}  // namespace skystop::render
