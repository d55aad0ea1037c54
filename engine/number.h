#pragma once
// The one number grammar of every file and flag skystop reads (worlds, pilots, parameter
// files, --set and the other numeric flags, CSV tables, sessions, gamepad configs).

#include <string_view>

namespace skystop {

/// A decimal number as YAML 1.2's core schema writes one, and nothing else: an optional sign,
/// digits with an optional fraction (".5", "1.", "2.25"), an optional exponent ("1e-3").
/// No spaces, no hex ("0x10", "0x1p1"), no "nan"; the value must be finite ("1e999" is
/// refused). With allow_infinite, "inf" and ".inf" (any case, signed) are read as infinities,
/// for the parameters whose range allows them. True with *out set, or false.
bool ParseDecimal(std::string_view text, double* out, bool allow_infinite = false);

/// An integer: an optional sign and decimal digits, within [lo, hi] (64-bit, no overflow).
bool ParseInt64(std::string_view text, long long* out, long long lo = -9223372036854775807ll - 1,
                long long hi = 9223372036854775807ll);

}  // namespace skystop
