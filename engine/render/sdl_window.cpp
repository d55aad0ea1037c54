#include "engine/render/sdl_window.h"

#include <SDL.h>

#include <stdexcept>

namespace skystop::render {

SdlWindow::SdlWindow(const std::string& title, int width, int height, const GlRendererOptions& options,
                     bool resizable) {
  if (SDL_InitSubSystem(SDL_INIT_VIDEO) != 0)
    throw std::runtime_error(std::string("window: SDL video init failed: ") + SDL_GetError());
  SDL_GL_SetAttribute(SDL_GL_CONTEXT_MAJOR_VERSION, 3);
  SDL_GL_SetAttribute(SDL_GL_CONTEXT_MINOR_VERSION, 3);
  SDL_GL_SetAttribute(SDL_GL_CONTEXT_PROFILE_MASK, SDL_GL_CONTEXT_PROFILE_CORE);
  SDL_GL_SetAttribute(SDL_GL_DOUBLEBUFFER, 1);
  SDL_GL_SetAttribute(SDL_GL_DEPTH_SIZE, 24);
  Uint32 flags = SDL_WINDOW_OPENGL | SDL_WINDOW_ALLOW_HIGHDPI;
  if (resizable) flags |= SDL_WINDOW_RESIZABLE;
  window_ = SDL_CreateWindow(title.c_str(), SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, width, height, flags);
  if (!window_) {
    const std::string e = SDL_GetError();
    SDL_QuitSubSystem(SDL_INIT_VIDEO);
    throw std::runtime_error("window: cannot create an OpenGL window: " + e);
  }
  context_ = SDL_GL_CreateContext(window_);
  if (!context_) {
    const std::string e = SDL_GetError();
    SDL_DestroyWindow(window_);
    SDL_QuitSubSystem(SDL_INIT_VIDEO);
    throw std::runtime_error("window: cannot create a GL 3.3 core context: " + e);
  }
  MakeCurrent();
  SDL_GL_SetSwapInterval(1);
  try {
    renderer_.Init(&SDL_GL_GetProcAddress, options);
  } catch (...) {
    SDL_GL_DeleteContext(context_);
    SDL_DestroyWindow(window_);
    SDL_QuitSubSystem(SDL_INIT_VIDEO);
    throw;
  }
}

SdlWindow::~SdlWindow() {
  MakeCurrent();
  renderer_.Shutdown();
  SDL_GL_MakeCurrent(window_, nullptr);
  SDL_GL_DeleteContext(context_);
  SDL_DestroyWindow(window_);
  SDL_QuitSubSystem(SDL_INIT_VIDEO);
}

void SdlWindow::MakeCurrent() {
  SDL_GL_MakeCurrent(window_, nullptr);
  if (SDL_GL_MakeCurrent(window_, static_cast<SDL_GLContext>(context_)) != 0)
    throw std::runtime_error(std::string("window: SDL_GL_MakeCurrent failed: ") + SDL_GetError());
}

void SdlWindow::Size(int* width, int* height) const { SDL_GL_GetDrawableSize(window_, width, height); }

void SdlWindow::Draw(const Scene& scene, std::vector<uint8_t>* rgb) {
  MakeCurrent();
  int w = 0, h = 0;
  Size(&w, &h);
  renderer_.Render(scene, w, h, 0);
  if (rgb) {
    rgb->resize(static_cast<size_t>(w) * h * 3);
    renderer_.ReadRgb(w, h, rgb->data(), 0);
  }
}

void SdlWindow::Swap() { SDL_GL_SwapWindow(window_); }

}  // namespace skystop::render
