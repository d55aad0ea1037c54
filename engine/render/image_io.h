#pragma once
// PNG files for frames, goldens and shots (stb_image / stb_image_write).

#include <cstdint>
#include <string>
#include <vector>

namespace skystop::render {

/// An 8-bit RGB image, rows top-down, tightly packed.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

/// An RGB image encoded as a whole PNG file.
std::string EncodePng(int width, int height, const uint8_t* rgb);
/// Writes an RGB PNG whole or not at all (WriteFileAtomic): throws WriteError naming the
/// file and the cause when it cannot be written, InputError when the target is not a file.
void WritePng(const std::string& path, int width, int height, const uint8_t* rgb);
/// Reads a PNG as RGB; returns false on failure.
bool ReadPng(const std::string& path, RgbImage* out);

}  // namespace skystop::render
