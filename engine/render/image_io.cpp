#include "engine/render/image_io.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb/stb_image_write.h>

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STBI_ONLY_PNG
#include <stb/stb_image.h>

namespace skystop::render {

bool WritePng(const std::string& path, int width, int height, const uint8_t* rgb) {
  return stbi_write_png(path.c_str(), width, height, 3, rgb, width * 3) != 0;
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
