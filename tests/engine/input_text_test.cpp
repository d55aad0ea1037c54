// The input layer's two shared rules, checked directly: the one number grammar every reader
// calls (engine/number.h) and the name and terminal checks of text from files (engine/text.h).
#include "engine/errors.h"
#include "engine/number.h"
#include "engine/text.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace skystop {
namespace {

TEST(NumberGrammar, ReadsDecimalsAndNothingElse) {
  double v = 0;
  for (const char* ok : {"0", "-0", "+1", "0.3", ".5", "1.", "2.25", "1e-3", "-1E+9", "007", "1e308"})
    EXPECT_TRUE(ParseDecimal(ok, &v)) << ok;
  EXPECT_TRUE(ParseDecimal("2.25", &v));
  EXPECT_EQ(v, 2.25);
  for (const char* bad : {"", " 0.3", "0.3 ", "0x10", "0x1p1", "0X1P-2", "inf", ".inf", "nan", ".nan", "1e999",
                          "-1e999", "1e", "e5", ".", "-", "+", "1,5", "1_000", "١", "0.3\n", "1e+", "--1", "1..2"})
    EXPECT_FALSE(ParseDecimal(bad, &v)) << bad;
}

TEST(NumberGrammar, InfinityOnlyWhereAllowed) {
  double v = 0;
  for (const char* s : {"inf", "-inf", ".inf", "-.Inf", "+.INF"}) {
    EXPECT_FALSE(ParseDecimal(s, &v)) << s;
    EXPECT_TRUE(ParseDecimal(s, &v, true)) << s;
    EXPECT_TRUE(std::isinf(v)) << s;
  }
  EXPECT_FALSE(ParseDecimal("nan", &v, true));
  EXPECT_FALSE(ParseDecimal("infinity", &v, true));
}

TEST(NumberGrammar, Int64WithoutOverflow) {
  long long v = 0;
  EXPECT_TRUE(ParseInt64("9223372036854775807", &v));
  EXPECT_EQ(v, 9223372036854775807ll);
  EXPECT_TRUE(ParseInt64("-9223372036854775808", &v));
  EXPECT_EQ(v, -9223372036854775807ll - 1);
  for (const char* bad : {"9223372036854775808", "-9223372036854775809", "18446744073709551616", "1.5", "1e3", " 1",
                          "1 ", "0x10", "", "-", "+"})
    EXPECT_FALSE(ParseInt64(bad, &v)) << bad;
  EXPECT_FALSE(ParseInt64("-1", &v, 0));
  EXPECT_FALSE(ParseInt64("11", &v, 0, 10));
}

TEST(TextChecks, NamesRefuseControlsFormatCharactersAndInvisibility) {
  EXPECT_EQ(NameProblem("forest"), "");
  EXPECT_EQ(NameProblem("Wald über Fluss"), "");
  EXPECT_EQ(NameProblem("森"), "");
  for (const char* bad : {"a\x01", "a\x7f", "a\xc2\x85", "a\xc2\x9b", "\xe2\x80\x8b", "a\xe2\x80\xae" "b",
                          "\xef\xbb\xbf" "a", "a\xe2\x81\xa0", "a\xc2\xad", "\xf3\xa0\x80\x81"})
    EXPECT_NE(NameProblem(bad), "") << bad;
  for (const char* invisible : {"", " ", "\xc2\xa0", "\xe3\x80\x80", "\xe3\x85\xa4", " \xe2\x80\x83 "})
    EXPECT_NE(NameProblem(invisible).find("visible"), std::string::npos) << invisible;
  EXPECT_NE(NameProblem("\xff"), "");
}

TEST(TextChecks, EscapesWhatATerminalWouldObey) {
  EXPECT_EQ(EscapeForTerminal("plain ± µ"), "plain ± µ");
  EXPECT_EQ(EscapeForTerminal("\x1b]0;x\x07"), "\\x1B]0;x\\x07");
  EXPECT_EQ(EscapeForTerminal("a\xe2\x80\xae" "b"), "a\\u{202E}b");
  EXPECT_EQ(EscapeForTerminal("\xc2\x9b" "2J"), "\\u{009B}2J");
  EXPECT_EQ(EscapeForTerminal("\xff"), "\\xFF");
  EXPECT_EQ(EscapeForTerminal("a\\x1B"), "a\\\\x1B");  // a backslash in the file is not an escape
  // Messages keep their line breaks and tabs, and nothing a terminal obeys.
  const InputError e(std::string("f.yaml:3: got '\x1b[2J\xe2\x80\x8b'\n\tnext"));
  EXPECT_STREQ(e.what(), "f.yaml:3: got '\\x1B[2J\\u{200B}'\n\tnext");
}

}  // namespace
}  // namespace skystop
