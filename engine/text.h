#pragma once
// Text from files, checked as names and escaped before it reaches a terminal.

#include <string>
#include <string_view>

namespace skystop {

/// Whether code point cp is a control character (C0, DEL, C1) or a Unicode format character
/// (general category Cf: U+200B zero-width space, U+202E bidi override, U+FEFF, ...), or a
/// line or paragraph separator (U+2028, U+2029).
bool IsControlOrFormat(char32_t cp);

/// "" when `name` is fit to show as a name: valid UTF-8 with no control or format character
/// and at least one visible character. Else what is wrong with it, for a message
/// ("expected a name with no control or format character, got U+200B at byte 3").
std::string NameProblem(std::string_view name);

/// `text` as it may be printed to a terminal: every control or format character, every byte
/// that is not UTF-8 and the backslash written as an escape (\x1B, \u{202E}, \\); the rest
/// as it is. ESC and OSC sequences from a file arrive as visible text.
std::string EscapeForTerminal(std::string_view text);

}  // namespace skystop
