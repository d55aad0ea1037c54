#include "engine/text.h"
#include "engine/errors.h"

#include <cstdio>

namespace skystop {
namespace {

// Decodes the UTF-8 sequence at text[i]: its code point and length, or length 0 when invalid.
size_t Decode(std::string_view t, size_t i, char32_t* cp) {
  const unsigned char c = static_cast<unsigned char>(t[i]);
  if (c < 0x80) return *cp = c, 1;
  size_t n = 0;
  char32_t v = 0;
  if ((c >> 5) == 0x6) n = 2, v = c & 0x1f;
  else if ((c >> 4) == 0xe) n = 3, v = c & 0x0f;
  else if ((c >> 3) == 0x1e) n = 4, v = c & 0x07;
  else return 0;
  if (i + n > t.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    const unsigned char cc = static_cast<unsigned char>(t[i + k]);
    if ((cc & 0xc0) != 0x80) return 0;
    v = (v << 6) | (cc & 0x3f);
  }
  static const char32_t kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
  if (v < kMin[n] || v > 0x10FFFF || (v >= 0xD800 && v <= 0xDFFF)) return 0;
  *cp = v;
  return n;
}

// Spaces and fillers: characters that draw nothing (Zs and the Hangul and Braille blanks).
bool IsBlank(char32_t cp) {
  return cp == 0x20 || cp == 0xA0 || cp == 0x1680 || (cp >= 0x2000 && cp <= 0x200A) || cp == 0x202F ||
         cp == 0x205F || cp == 0x3000 || cp == 0x115F || cp == 0x1160 || cp == 0x3164 || cp == 0xFFA0 ||
         cp == 0x2800 || cp == 0x034F;
}

std::string CodePoint(char32_t cp) {
  char b[16];
  std::snprintf(b, sizeof b, "U+%04X", static_cast<unsigned>(cp));
  return b;
}

}  // namespace

bool IsControlOrFormat(char32_t cp) {
  if (cp < 0x20 || (cp >= 0x7F && cp <= 0x9F)) return true;  // C0, DEL, C1
  // Unicode's format characters (Cf), and the line and paragraph separators.
  static const char32_t kRanges[][2] = {
      {0x00AD, 0x00AD},   {0x0600, 0x0605},   {0x061C, 0x061C},   {0x06DD, 0x06DD},   {0x070F, 0x070F},
      {0x0890, 0x0891},   {0x08E2, 0x08E2},   {0x180E, 0x180E},   {0x200B, 0x200F},   {0x2028, 0x202E},
      {0x2060, 0x2064},   {0x2066, 0x206F},   {0xFEFF, 0xFEFF},   {0xFFF9, 0xFFFB},   {0x110BD, 0x110BD},
      {0x110CD, 0x110CD}, {0x13430, 0x1343F}, {0x1BCA0, 0x1BCA3}, {0x1D173, 0x1D17A}, {0xE0001, 0xE0001},
      {0xE0020, 0xE007F}};
  for (const auto& r : kRanges)
    if (cp >= r[0] && cp <= r[1]) return true;
  return false;
}

std::string NameProblem(std::string_view name) {
  bool visible = false;
  for (size_t i = 0; i < name.size();) {
    char32_t cp = 0;
    const size_t n = Decode(name, i, &cp);
    if (n == 0) return "expected UTF-8 text, got a byte that is not UTF-8 at byte " + std::to_string(i);
    if (IsControlOrFormat(cp))
      return "expected a name with no control or format character, got " + CodePoint(cp) + " at byte " +
             std::to_string(i);
    visible = visible || !IsBlank(cp);
    i += n;
  }
  if (!visible) return "expected a name with a visible character, got only spaces or nothing";
  return "";
}

namespace {

std::string Escape(std::string_view text, bool keep_layout) {
  std::string out;
  out.reserve(text.size());
  char b[16];
  for (size_t i = 0; i < text.size();) {
    char32_t cp = 0;
    const size_t n = Decode(text, i, &cp);
    if (n == 0) {
      std::snprintf(b, sizeof b, "\\x%02X", static_cast<unsigned char>(text[i]));
      out += b;
      ++i;
      continue;
    }
    if (keep_layout && (cp == '\n' || cp == '\t')) out += static_cast<char>(cp);
    else if (cp == '\\' && !keep_layout) out += "\\\\";
    else if (cp < 0x80 && IsControlOrFormat(cp)) std::snprintf(b, sizeof b, "\\x%02X", static_cast<unsigned>(cp)), out += b;
    else if (IsControlOrFormat(cp)) std::snprintf(b, sizeof b, "\\u{%04X}", static_cast<unsigned>(cp)), out += b;
    else out.append(text.substr(i, n));
    i += n;
  }
  return out;
}

}  // namespace

std::string EscapeForTerminal(std::string_view text) { return Escape(text, false); }

std::string TerminalSafe(const std::string& message) { return Escape(message, true); }

}  // namespace skystop
