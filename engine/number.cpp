#include "engine/number.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

namespace skystop {
namespace {

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// Whether text is [sign] (digits [. digits*] | . digits) [e [sign] digits].
bool DecimalShape(std::string_view s) {
  size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  size_t digits = 0;
  while (i < s.size() && IsDigit(s[i])) ++i, ++digits;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && IsDigit(s[i])) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    size_t exp = 0;
    while (i < s.size() && IsDigit(s[i])) ++i, ++exp;
    if (exp == 0) return false;
  }
  return i == s.size();
}

bool IsInfinity(std::string_view s, double* out) {
  double sign = 1;
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) {
    sign = s[0] == '-' ? -1 : 1;
    s.remove_prefix(1);
  }
  if (!s.empty() && s[0] == '.') s.remove_prefix(1);
  if (s.size() != 3) return false;
  std::string l;
  for (char c : s) l += static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  if (l != "inf") return false;
  *out = sign * std::numeric_limits<double>::infinity();
  return true;
}

}  // namespace

bool ParseDecimal(std::string_view text, double* out, bool allow_infinite) {
  if (allow_infinite && IsInfinity(text, out)) return true;
  if (text.size() > 400 || !DecimalShape(text)) return false;
  // strtod reads exactly the shape checked above (the C locale's decimal point).
  const std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool ParseInt64(std::string_view text, long long* out, long long lo, long long hi) {
  size_t i = 0;
  const bool neg = !text.empty() && text[0] == '-';
  if (!text.empty() && (text[0] == '+' || text[0] == '-')) ++i;
  if (i == text.size()) return false;
  // Magnitudes in unsigned arithmetic, overflow checked digit by digit.
  unsigned long long mag = 0;
  const unsigned long long limit = neg ? 9223372036854775808ull : 9223372036854775807ull;
  for (; i < text.size(); ++i) {
    if (!IsDigit(text[i])) return false;
    const unsigned d = static_cast<unsigned>(text[i] - '0');
    if (mag > (limit - d) / 10) return false;
    mag = mag * 10 + d;
  }
  const long long v = neg ? (mag == 9223372036854775808ull ? std::numeric_limits<long long>::min()
                                                           : -static_cast<long long>(mag))
                          : static_cast<long long>(mag);
  if (v < lo || v > hi) return false;
  *out = v;
  return true;
}

}  // namespace skystop
