#include "engine/render/image_io.h"

#include "engine/errors.h"

#include <stdexcept>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb/stb_image_write.h>

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STBI_ONLY_PNG
#include <stb/stb_image.h>

namespace skystop::render {

std::string EncodePng(int width, int height, const uint8_t* rgb) {
  std::string png;
  auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<size_t>(size));
  };
  if (stbi_write_png_to_func(append, &png, width, height, 3, rgb, width * 3) == 0)
    throw std::runtime_error("cannot encode a " + std::to_string(width) + "x" + std::to_string(height) + " PNG");
  return png;
}

void WritePng(const std::string& path, int width, int height, const uint8_t* rgb) {
  WriteFileAtomic(path, EncodePng(width, height, rgb));
}

bool ReadPng(const std::string& path, RgbImage* out) {
  int w = 0, h = 0, n = 0;
  unsigned char* p = stbi_load(path.c_str(), &w, &h, &n, 3);
  if (!p) return false;
  out->width = w;
  out->height = h;
  out->rgb.assign(p, p + static_cast<size_t>(w) * h * 3);
  stbi_image_free(p);
  return true;
}

}  // namespace skystop::render
