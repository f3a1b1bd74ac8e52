#pragma once
// The special tokens of aben's vocabularies, defined once. The trainers put them first, in this
// order, so a trained vocabulary has [PAD]=0, [UNK]=1, [CLS]=2, [SEP]=3, [MASK]=4. A BERT
// vocab.txt has them elsewhere ([PAD]=0, [UNK]=100, [CLS]=101, [SEP]=102, [MASK]=103), so code
// looks ids up with special_ids() instead of assuming numbers.
//
// The decoder uses [CLS] as begin-of-sentence and [SEP] as end-of-sentence (kBosToken,
// kEosToken), as BERT wraps a sentence in [CLS] ... [SEP]; [PAD] pads batches.
#include <array>
#include <string_view>

namespace aben::text {

inline constexpr std::string_view kPadToken = "[PAD]";
inline constexpr std::string_view kUnkToken = "[UNK]";
inline constexpr std::string_view kClsToken = "[CLS]";
inline constexpr std::string_view kSepToken = "[SEP]";
inline constexpr std::string_view kMaskToken = "[MASK]";
inline constexpr std::string_view kBosToken = kClsToken;
inline constexpr std::string_view kEosToken = kSepToken;

// The order in which the trainers write them (ids 0..4 of a trained vocabulary).
inline constexpr std::array<std::string_view, 5> kSpecialTokens = {kPadToken, kUnkToken, kClsToken, kSepToken,
                                                                   kMaskToken};

// The WordPiece continuation prefix ("spray ##er").
inline constexpr std::string_view kContinuationPrefix = "##";

}  // namespace aben::text
