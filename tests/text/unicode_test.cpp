#include "aben/text/unicode.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace aben::text {
namespace {

TEST(Utf8, RoundTripsEveryPlane) {
  const std::u32string cps = U"a\u00e9\u20ac\U0001F34E\u4e2d\U0010FFFF";
  EXPECT_EQ(utf8_decode(utf8_encode(cps)), cps);
  EXPECT_EQ(utf8_encode(U"\u00e9"), "\xc3\xa9");
}

TEST(Utf8, DropsInvalidBytesLikePythonIgnore) {
  EXPECT_EQ(utf8_decode("a\xff"
                        "b"),
            U"ab");  // invalid lead byte
  EXPECT_EQ(utf8_decode("\xe2\x82"
                        "a"),
            U"a");                                  // truncated 3-byte sequence
  EXPECT_EQ(utf8_decode("x\xed\xa0\x80y"), U"xy");  // encoded surrogate
  EXPECT_EQ(utf8_decode("\xc0\xaf"
                        "z"),
            U"z");                                    // overlong '/'
  EXPECT_EQ(utf8_decode("\xf4\x90\x80\x80!"), U"!");  // above U+10FFFF
  EXPECT_EQ(utf8_decode("\x80\x80"
                        "ok\xe2"),
            U"ok");  // stray continuations, truncated end
}

TEST(Utf8, EncodeRejectsSurrogatesAndOutOfRange) {
  EXPECT_THROW(utf8_encode(std::u32string(1, char32_t{0xD800})), std::invalid_argument);
  EXPECT_THROW(utf8_encode(std::u32string(1, char32_t{0x110000})), std::invalid_argument);
}

TEST(UnicodeClasses, PythonSpaceIsExactlyStrIsspace) {
  // The code points for which CPython 3.11 (Unicode 14) str.isspace() is true.
  const std::vector<char32_t> want = {0x9,    0xa,    0xb,    0xc,    0xd,    0x1c,   0x1d,   0x1e,
                                      0x1f,   0x20,   0x85,   0xa0,   0x1680, 0x2000, 0x2001, 0x2002,
                                      0x2003, 0x2004, 0x2005, 0x2006, 0x2007, 0x2008, 0x2009, 0x200a,
                                      0x2028, 0x2029, 0x202f, 0x205f, 0x3000};
  std::vector<char32_t> got;
  for (char32_t c = 0; c < 0x110000; ++c)
    if (is_python_space(c)) got.push_back(c);
  EXPECT_EQ(got, want);
}

TEST(UnicodeClasses, AsciiPunctuationRangesAndUnicodeP) {
  for (char32_t c = 0; c < 128; ++c) {
    const bool want =
        (c >= 33 && c <= 47) || (c >= 58 && c <= 64) || (c >= 91 && c <= 96) || (c >= 123 && c <= 126);
    EXPECT_EQ(is_bert_punctuation(c), want) << "code point " << static_cast<int>(c);
  }
  for (char32_t c : {U'\u00bf', U'\u2014', U'\u201c', U'\u3001', U'\u2026', U'\uff01', U'\u203d'})
    EXPECT_TRUE(is_bert_punctuation(c)) << static_cast<int>(c);
  for (char32_t c : {U'\u00b0', U'\u20ac', U'\u00b2', U'\u2603', U'a', U'\u00e9'})  // So, Sc, No, So, L
    EXPECT_FALSE(is_bert_punctuation(c)) << static_cast<int>(c);
}

TEST(UnicodeClasses, ControlAndWhitespace) {
  EXPECT_FALSE(is_bert_control(U'\t'));
  EXPECT_FALSE(is_bert_control(U'\n'));
  EXPECT_FALSE(is_bert_control(U'\r'));
  for (char32_t c :
       {U'\x01', U'\x7f', U'\u0085', U'\u00ad', U'\u200b', U'\u200d', U'\u2060', U'\ufeff', U'\u180e'})
    EXPECT_TRUE(is_bert_control(c)) << static_cast<int>(c);
  EXPECT_FALSE(is_bert_control(U'a'));
  EXPECT_TRUE(is_bert_whitespace(U'\u00a0'));
  EXPECT_TRUE(is_bert_whitespace(U'\u3000'));
  EXPECT_FALSE(is_bert_whitespace(U'\u2028'));  // Zl: not BERT whitespace, but str.split() splits on it
  EXPECT_FALSE(is_bert_whitespace(U'\x0b'));
}

TEST(UnicodeClasses, CjkBlocksOnly) {
  EXPECT_TRUE(is_cjk_char(U'\u4e2d'));
  EXPECT_TRUE(is_cjk_char(U'\U00020000'));
  EXPECT_TRUE(is_cjk_char(U'\uf900'));
  EXPECT_FALSE(is_cjk_char(U'\u3053'));  // Hiragana
  EXPECT_FALSE(is_cjk_char(U'\uac00'));  // Hangul
  EXPECT_FALSE(is_cjk_char(U'\uff01'));
}

TEST(UnicodeCase, LowerUsesFullMappingAndFinalSigma) {
  EXPECT_EQ(to_lower(U"BRING Me"), U"bring me");
  EXPECT_EQ(to_lower(U"\u00c0\u00c9"), U"\u00e0\u00e9");
  EXPECT_EQ(to_lower(U"\u0130"), U"i\u0307");                                     // İ -> i + combining dot
  EXPECT_EQ(to_lower(U"\u039f\u0394\u039f\u03a3"), U"\u03bf\u03b4\u03bf\u03c2");  // final sigma
  EXPECT_EQ(to_lower(U"\u03a3\u039f"), U"\u03c3\u03bf");                          // not final
  EXPECT_EQ(to_lower(U"\u1e9e"), U"\u00df");                                      // capital sharp s
}

TEST(UnicodeCase, StripAccentsDecomposesAndDropsMn) {
  EXPECT_EQ(strip_accents(U"caf\u00e9"), U"cafe");
  EXPECT_EQ(strip_accents(U"cafe\u0301"), U"cafe");
  EXPECT_EQ(strip_accents(U"\u00c5ngstr\u00f6m"), U"Angstrom");
  EXPECT_EQ(strip_accents(U"\u0142\u00f8\u00e6"), U"\u0142\u00f8\u00e6");  // no decomposition
  EXPECT_EQ(strip_accents(U"\u0928\u092e\u0938\u094d\u0924\u0947"),
            U"\u0928\u092e\u0938\u0924");  // Devanagari Mn
}

}  // namespace
}  // namespace aben::text
