#pragma once
// The Porter stemmer exactly as NLTK 3.8's PorterStemmer in its default NLTK_EXTENSIONS
// mode (nltk/stem/porter.py), which differs from the original algorithm (and from
// libstemmer's "porter"): irregular forms (dying -> die, skies -> sky, ...), words of one or
// two letters are left alone, -ies/-ied on four-letter words -> -ie, y -> i only after a
// consonant that is not the first letter, alli -> al before step 2, bli -> ble, fulli -> ful,
// logi -> log with the l kept in the stem, and the two-letter *o condition.
#include <string>
#include <string_view>

namespace aben::metrics {

// Input is expected lowercase (tokenizer.hpp); it is lowercased again as NLTK does.
std::string porter_stem_nltk(std::string_view word);

}  // namespace aben::metrics
