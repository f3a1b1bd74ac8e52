#pragma once
// UTF-8 conversion and the Unicode character classes of google-research/bert's tokenization.py,
// on ICU (libicu-dev). ICU 72 implements Unicode 15.0 but the reference files were made with
// Python 3.11 (unicodedata 14.0), so the character classes below treat code points first
// assigned after Unicode 14.0 (u_charAge) as unassigned, as Python 3.11 does. Lowercasing and NFD
// come from ICU as they are (Unicode 15 added no case pairs or decompositions to older text).
#include <string>
#include <string_view>

namespace aben::text {

// UTF-8 -> code points. Invalid bytes (bad lead or continuation bytes, overlong forms,
// surrogates, values above U+10FFFF, truncated sequences) are dropped, like BERT's
// convert_to_unicode (Python's bytes.decode("utf-8", "ignore")).
std::u32string utf8_decode(std::string_view utf8);
// Code points -> UTF-8. Throws std::invalid_argument on a surrogate or a value above U+10FFFF.
std::string utf8_encode(std::u32string_view text);
void utf8_append(std::string& out, char32_t c);

// BERT's _is_whitespace: ' ', \t, \n, \r and category Zs.
bool is_bert_whitespace(char32_t c);
// BERT's _is_control: categories Cc and Cf, except \t, \n, \r.
bool is_bert_control(char32_t c);
// BERT's _is_punctuation: ASCII 33-47, 58-64, 91-96, 123-126, and every category P*.
bool is_bert_punctuation(char32_t c);
// BERT's _is_chinese_char: the CJK Unified Ideographs blocks (not Hiragana, Katakana, Hangul).
bool is_cjk_char(char32_t c);
// Python's str.isspace(), which str.split() and str.strip() use (Zs, Zl, Zp, and bidi classes
// WS/B/S: \t \n \v \f \r, U+001C..U+001F, U+0085).
bool is_python_space(char32_t c);
// Unicode general category Mn (non-spacing mark), which BERT's accent stripping drops.
bool is_nonspacing_mark(char32_t c);

// Python's str.lower(): full case mapping (SpecialCasing, e.g. U+0130 -> "i\u0307") with the
// Final_Sigma rule, language-independent.
std::u32string to_lower(std::u32string_view text);
// BERT's _run_strip_accents: NFD, then drop every Mn code point.
std::u32string strip_accents(std::u32string_view text);

}  // namespace aben::text
