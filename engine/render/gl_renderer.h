#pragma once
// Stage two of rendering: the one OpenGL 3.3 core renderer. It draws a Scene into whichever
// context is current (an OSMesa buffer or an SDL window). GL functions are loaded per
// context through glad (MX mode): nothing here calls a gl* symbol directly, so libGL and
// libOSMesa can share one binary.

#include "engine/render/scene.h"

#include <cstdint>
#include <memory>
#include <string>

namespace skystop::render {

/// Looks up a GL function of the current context (OSMesaGetProcAddress, SDL_GL_GetProcAddress).
using GlProcLoader = void* (*)(const char* name);

/// Assets root: env SKYSTOP_ASSETS, else the compile definition SKYSTOP_ASSETS_DIR.
std::string AssetsDir();

/// Renderer settings, fixed at Init.
struct GlRendererOptions {
  std::string assets_dir;   ///< empty: AssetsDir()
  std::string font_path;    ///< empty: DefaultFontPath()
  int shadow_map_size = 2048;
  int samples = 0;          ///< MSAA samples (0 or 1: none; 4 looks smoother, ~3x slower on llvmpipe)
  /// Scale of the 3-D views' resolution (0.25..1). Below 1 the world is drawn into a smaller
  /// buffer and stretched to the target with linear filtering, and the HUD is drawn at full
  /// resolution on top: the way to interactive frame rates on software GL. MSAA is off then.
  float render_scale = 1.0f;
};

/// Draws Scenes with the GL context that was current at Init (make it current before Render).
class GlRenderer {
 public:
  GlRenderer();
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  /// Loads GL through `load`, compiles the shaders, bakes the font. Throws std::runtime_error
  /// (missing shader file, compile error, GL older than 3.3).
  void Init(GlProcLoader load, const GlRendererOptions& options = {});
  /// Draws `scene` into framebuffer `fbo` (0: the default) of size width x height.
  void Render(const Scene& scene, int width, int height, unsigned fbo = 0);
  /// Reads the colour of framebuffer `fbo` as RGB rows top-down (rgb: width*height*3 bytes).
  void ReadRgb(int width, int height, uint8_t* rgb, unsigned fbo = 0);
  /// Releases GL objects; call with the context current (the destructor cannot know).
  void Shutdown();
  /// "renderer / version" of the context, for logs.
  std::string Description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skystop::render
