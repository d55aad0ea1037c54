#pragma once
// An SDL2 window with a GL 3.3 core context, drawn by the same GlRenderer as the offscreen
// path (for the interactive game). Headless runs can use SDL_VIDEODRIVER=offscreen (EGL).

#include "engine/render/gl_renderer.h"
#include "engine/render/scene.h"

#include <cstdint>
#include <string>
#include <vector>

struct SDL_Window;

namespace skystop::render {

/// A window, its GL context and a renderer bound to it.
class SdlWindow {
 public:
  /// Opens the window. Throws std::runtime_error if SDL or the GL 3.3 core context fails.
  SdlWindow(const std::string& title, int width, int height, const GlRendererOptions& options = {},
            bool resizable = true);
  ~SdlWindow();
  SdlWindow(const SdlWindow&) = delete;
  SdlWindow& operator=(const SdlWindow&) = delete;

  /// Makes the context current (releasing it first: SDL skips a context it believes current,
  /// which is wrong after an OSMesa context was made current on this thread).
  void MakeCurrent();
  /// Draws `scene` into the back buffer; if rgb is non-null, reads it back (RGB, top-down).
  void Draw(const Scene& scene, std::vector<uint8_t>* rgb = nullptr);
  /// Shows the back buffer.
  void Swap();
  /// Drawable size in pixels.
  void Size(int* width, int* height) const;
  SDL_Window* window() const { return window_; }
  std::string Description() const { return renderer_.Description(); }

 private:
  SDL_Window* window_ = nullptr;
  void* context_ = nullptr;  // SDL_GLContext
  GlRenderer renderer_;
};

}  // namespace skystop::render
