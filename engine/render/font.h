#pragma once
// A TrueType font baked into a single-channel atlas (stb_truetype), CPU side only; the GL
// renderer uploads the pixels. The atlas also holds a solid white block for rectangles.

#include <functional>
#include <string>
#include <vector>

namespace skystop::render {

/// Printable ASCII glyphs baked at one pixel size, scaled at draw time.
class FontAtlas {
 public:
  /// Loads and bakes `ttf_path`; returns false (and leaves the atlas empty) on failure.
  bool Load(const std::string& ttf_path, float bake_px = 40.0f);
  bool loaded() const { return !glyphs_.empty(); }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<unsigned char>& pixels() const { return pixels_; }
  /// Texture coordinates of the centre of the white block.
  float white_u() const { return white_u_; }
  float white_v() const { return white_v_; }

  /// One glyph quad in pixels (y down) with its texture coordinates.
  struct Quad {
    float x0, y0, x1, y1, s0, t0, s1, t1;
  };
  /// Lays out `text` with the top of the line box at (x, y), glyph height `size_px`.
  void Layout(const std::string& text, float x, float y, float size_px,
              const std::function<void(const Quad&)>& emit) const;
  /// Advance width of `text` in pixels at `size_px`.
  float Width(const std::string& text, float size_px) const;

 private:
  struct Glyph {
    float x0, y0, x1, y1;       // quad relative to the pen at the baseline, bake pixels
    float s0, t0, s1, t1;       // atlas coordinates
    float advance;              // bake pixels
  };
  std::vector<Glyph> glyphs_;   // code points 32..126
  float bake_px_ = 0, ascent_px_ = 0;
  int width_ = 0, height_ = 0;
  float white_u_ = 0, white_v_ = 0;
  std::vector<unsigned char> pixels_;
};

/// The HUD font: env SKYSTOP_FONT, else DejaVuSans from fonts-dejavu-core.
std::string DefaultFontPath();

}  // namespace skystop::render
