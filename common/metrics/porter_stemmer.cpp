#include "aben/metrics/porter_stemmer.hpp"

#include <functional>
#include <unordered_map>
#include <vector>

namespace aben::metrics {
namespace {

bool is_vowel_letter(char c) { return c == 'a' || c == 'e' || c == 'i' || c == 'o' || c == 'u'; }

bool is_consonant(const std::string& w, std::size_t i) {
  if (is_vowel_letter(w[i])) return false;
  if (w[i] == 'y') return i == 0 ? true : !is_consonant(w, i - 1);
  return true;
}

// Number of "vc" transitions in the consonant/vowel pattern.
int measure(const std::string& stem) {
  int m = 0;
  for (std::size_t i = 0; i + 1 < stem.size(); ++i)
    if (!is_consonant(stem, i) && is_consonant(stem, i + 1)) ++m;
  return m;
}

bool contains_vowel(const std::string& stem) {
  for (std::size_t i = 0; i < stem.size(); ++i)
    if (!is_consonant(stem, i)) return true;
  return false;
}

bool ends_double_consonant(const std::string& w) {
  return w.size() >= 2 && w[w.size() - 1] == w[w.size() - 2] && is_consonant(w, w.size() - 1);
}

bool ends_cvc(const std::string& w) {
  const std::size_t n = w.size();
  if (n >= 3 && is_consonant(w, n - 3) && !is_consonant(w, n - 2) && is_consonant(w, n - 1) &&
      w[n - 1] != 'w' && w[n - 1] != 'x' && w[n - 1] != 'y')
    return true;
  return n == 2 && !is_consonant(w, 0) && is_consonant(w, 1);  // NLTK extension
}

bool ends_with(const std::string& w, std::string_view s) {
  return w.size() >= s.size() && std::string_view(w).substr(w.size() - s.size()) == s;
}

std::string strip(const std::string& w, std::string_view suffix) {
  return w.substr(0, w.size() - suffix.size());
}

struct Rule {
  std::string_view suffix;  // "*d": ends in a double consonant
  std::string replacement;
  std::function<bool(const std::string&)> condition;  // empty: always
};

std::string apply_rule_list(const std::string& word, const std::vector<Rule>& rules) {
  for (const auto& rule : rules) {
    if (rule.suffix == "*d" && ends_double_consonant(word)) {
      const std::string stem = word.substr(0, word.size() - 2);
      if (!rule.condition || rule.condition(stem)) return stem + rule.replacement;
      return word;
    }
    if (ends_with(word, rule.suffix)) {
      const std::string stem = strip(word, rule.suffix);
      if (!rule.condition || rule.condition(stem)) return stem + rule.replacement;
      return word;
    }
  }
  return word;
}

bool positive_measure(const std::string& s) { return measure(s) > 0; }

std::string step1a(const std::string& word) {
  if (ends_with(word, "ies") && word.size() == 4) return strip(word, "ies") + "ie";
  static const std::vector<Rule> rules = {
      {"sses", "ss", {}}, {"ies", "i", {}}, {"ss", "ss", {}}, {"s", "", {}}};
  return apply_rule_list(word, rules);
}

std::string step1b(const std::string& word) {
  if (ends_with(word, "ied")) return strip(word, "ied") + (word.size() == 4 ? "ie" : "i");
  if (ends_with(word, "eed")) {
    const std::string stem = strip(word, "eed");
    return measure(stem) > 0 ? stem + "ee" : word;
  }
  std::string intermediate;
  bool succeeded = false;
  for (std::string_view suffix : {std::string_view("ed"), std::string_view("ing")}) {
    if (ends_with(word, suffix)) {
      intermediate = strip(word, suffix);
      if (contains_vowel(intermediate)) {
        succeeded = true;
        break;
      }
    }
  }
  if (!succeeded) return word;
  // An empty intermediate stem cannot occur: it would contain no vowel.
  const char last = intermediate.back();
  const std::vector<Rule> rules = {
      {"at", "ate", {}},
      {"bl", "ble", {}},
      {"iz", "ize", {}},
      {"*d", std::string(1, last),
       [last](const std::string&) { return last != 'l' && last != 's' && last != 'z'; }},
      {"", "e", [](const std::string& stem) { return measure(stem) == 1 && ends_cvc(stem); }},
  };
  return apply_rule_list(intermediate, rules);
}

std::string step1c(const std::string& word) {
  static const std::vector<Rule> rules = {{"y", "i", [](const std::string& stem) {
                                             return stem.size() > 1 && is_consonant(stem, stem.size() - 1);
                                           }}};
  return apply_rule_list(word, rules);
}

std::string step2(const std::string& word) {
  if (ends_with(word, "alli") && positive_measure(strip(word, "alli")))
    return step2(strip(word, "alli") + "al");
  const std::vector<Rule> rules = {
      {"ational", "ate", positive_measure},
      {"tional", "tion", positive_measure},
      {"enci", "ence", positive_measure},
      {"anci", "ance", positive_measure},
      {"izer", "ize", positive_measure},
      {"bli", "ble", positive_measure},
      {"alli", "al", positive_measure},
      {"entli", "ent", positive_measure},
      {"eli", "e", positive_measure},
      {"ousli", "ous", positive_measure},
      {"ization", "ize", positive_measure},
      {"ation", "ate", positive_measure},
      {"ator", "ate", positive_measure},
      {"alism", "al", positive_measure},
      {"iveness", "ive", positive_measure},
      {"fulness", "ful", positive_measure},
      {"ousness", "ous", positive_measure},
      {"aliti", "al", positive_measure},
      {"iviti", "ive", positive_measure},
      {"biliti", "ble", positive_measure},
      {"fulli", "ful", positive_measure},
      // The 'l' of 'logi' stays with the stem: the condition looks at word[:-3].
      {"logi", "log",
       [&word](const std::string&) { return positive_measure(word.substr(0, word.size() - 3)); }},
  };
  return apply_rule_list(word, rules);
}

std::string step3(const std::string& word) {
  static const std::vector<Rule> rules = {
      {"icate", "ic", positive_measure}, {"ative", "", positive_measure},  {"alize", "al", positive_measure},
      {"iciti", "ic", positive_measure}, {"ical", "ic", positive_measure}, {"ful", "", positive_measure},
      {"ness", "", positive_measure},
  };
  return apply_rule_list(word, rules);
}

std::string step4(const std::string& word) {
  static const auto gt1 = [](const std::string& s) { return measure(s) > 1; };
  static const std::vector<Rule> rules = {
      {"al", "", gt1},
      {"ance", "", gt1},
      {"ence", "", gt1},
      {"er", "", gt1},
      {"ic", "", gt1},
      {"able", "", gt1},
      {"ible", "", gt1},
      {"ant", "", gt1},
      {"ement", "", gt1},
      {"ment", "", gt1},
      {"ent", "", gt1},
      {"ion", "",
       [](const std::string& s) { return measure(s) > 1 && (s.back() == 's' || s.back() == 't'); }},
      {"ou", "", gt1},
      {"ism", "", gt1},
      {"ate", "", gt1},
      {"iti", "", gt1},
      {"ous", "", gt1},
      {"ive", "", gt1},
      {"ize", "", gt1},
  };
  return apply_rule_list(word, rules);
}

std::string step5a(const std::string& word) {
  if (ends_with(word, "e")) {
    const std::string stem = strip(word, "e");
    const int m = measure(stem);
    if (m > 1) return stem;
    if (m == 1 && !ends_cvc(stem)) return stem;
  }
  return word;
}

std::string step5b(const std::string& word) {
  const std::vector<Rule> rules = {
      {"ll", "l", [&word](const std::string&) { return measure(word.substr(0, word.size() - 1)) > 1; }}};
  return apply_rule_list(word, rules);
}

const std::unordered_map<std::string, std::string>& irregular_forms() {
  static const std::unordered_map<std::string, std::string> pool = [] {
    const std::vector<std::pair<std::string, std::vector<std::string>>> forms = {
        {"sky", {"sky", "skies"}},
        {"die", {"dying"}},
        {"lie", {"lying"}},
        {"tie", {"tying"}},
        {"news", {"news"}},
        {"inning", {"innings", "inning"}},
        {"outing", {"outings", "outing"}},
        {"canning", {"cannings", "canning"}},
        {"howe", {"howe"}},
        {"proceed", {"proceed"}},
        {"exceed", {"exceed"}},
        {"succeed", {"succeed"}},
    };
    std::unordered_map<std::string, std::string> p;
    for (const auto& [key, values] : forms)
      for (const auto& v : values) p[v] = key;
    return p;
  }();
  return pool;
}

}  // namespace

std::string porter_stem_nltk(std::string_view word_in) {
  std::string word(word_in);
  for (auto& c : word)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  const auto& pool = irregular_forms();
  if (auto it = pool.find(word); it != pool.end()) return it->second;
  if (word.size() <= 2) return word;
  std::string stem = step1a(word);
  stem = step1b(stem);
  stem = step1c(stem);
  stem = step2(stem);
  stem = step3(stem);
  stem = step4(stem);
  stem = step5a(stem);
  stem = step5b(stem);
  return stem;
}

}  // namespace aben::metrics
