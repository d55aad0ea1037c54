#include "engine/render/font.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

#define STB_TRUETYPE_IMPLEMENTATION
#define STBTT_STATIC
#include <stb/stb_truetype.h>

namespace skystop::render {

std::string DefaultFontPath() {
  if (const char* e = std::getenv("SKYSTOP_FONT"); e && *e) return e;
  return "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
}

bool FontAtlas::Load(const std::string& ttf_path, float bake_px) {
  glyphs_.clear();
  std::ifstream f(ttf_path, std::ios::binary);
  if (!f) return false;
  std::vector<unsigned char> ttf((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  stbtt_fontinfo info;
  if (ttf.empty() || !stbtt_InitFont(&info, ttf.data(), stbtt_GetFontOffsetForIndex(ttf.data(), 0)))
    return false;

  // Glyphs go into the top width x width square; an 8-row white block sits below it.
  const int w = 512, glyph_rows = 512, white_rows = 8;
  width_ = w;
  height_ = glyph_rows + white_rows;
  pixels_.assign(static_cast<size_t>(w) * height_, 0);
  stbtt_pack_context pc;
  if (!stbtt_PackBegin(&pc, pixels_.data(), w, glyph_rows, w, 1, nullptr)) return false;
  stbtt_PackSetOversampling(&pc, 2, 2);
  stbtt_packedchar pcs[95];
  const int ok = stbtt_PackFontRange(&pc, ttf.data(), 0, bake_px, 32, 95, pcs);
  stbtt_PackEnd(&pc);
  if (!ok) return false;
  for (int y = glyph_rows; y < height_; ++y)
    for (int x = 0; x < w; ++x) pixels_[static_cast<size_t>(y) * w + x] = 255;
  white_u_ = 0.5f;
  white_v_ = (glyph_rows + 0.5f * white_rows) / static_cast<float>(height_);

  int ascent = 0, descent = 0, gap = 0;
  stbtt_GetFontVMetrics(&info, &ascent, &descent, &gap);
  ascent_px_ = static_cast<float>(ascent) * stbtt_ScaleForPixelHeight(&info, bake_px);
  bake_px_ = bake_px;
  for (int c = 0; c < 95; ++c) {
    float px = 0, py = 0;
    stbtt_aligned_quad q;
    stbtt_GetPackedQuad(pcs, w, height_, c, &px, &py, &q, 0);
    glyphs_.push_back(Glyph{q.x0, q.y0, q.x1, q.y1, q.s0, q.t0, q.s1, q.t1, pcs[c].xadvance});
  }
  return true;
}

void FontAtlas::Layout(const std::string& text, float x, float y, float size_px,
                       const std::function<void(const Quad&)>& emit) const {
  if (glyphs_.empty()) return;
  const float k = size_px / bake_px_;
  const float base = y + ascent_px_ * k;
  float pen = x;
  for (unsigned char ch : text) {
    if (ch < 32 || ch > 126) ch = '?';
    const Glyph& g = glyphs_[ch - 32];
    if (ch != ' ')
      emit(Quad{pen + g.x0 * k, base + g.y0 * k, pen + g.x1 * k, base + g.y1 * k, g.s0, g.t0, g.s1, g.t1});
    pen += g.advance * k;
  }
}

float FontAtlas::Width(const std::string& text, float size_px) const {
  if (glyphs_.empty()) return 0;
  float w = 0;
  for (unsigned char ch : text) w += glyphs_[(ch < 32 || ch > 126 ? '?' : ch) - 32].advance;
  return w * size_px / bake_px_;
}

}  // namespace skystop::render
