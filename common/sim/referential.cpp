#include "aben/sim/referential.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include "aben/sim/vocabulary.hpp"

namespace aben::sim {
namespace {

// The words of a label: "teddy bear" -> "teddy", "bear".
std::vector<std::string> words_of(const std::string& label) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < label.size()) {
    const std::size_t j = std::min(label.find(' ', i), label.size());
    out.push_back(label.substr(i, j - i));
    i = j + 1;
  }
  return out;
}

// Every word the reader knows, mapped to its canonical form. Multi-word kinds are joined
// later from their parts ("teddy" "bear").
const std::map<std::string, std::string>& lexicon() {
  static const std::map<std::string, std::string> m = [] {
    std::map<std::string, std::string> w;
    for (const auto& kind : object_kinds())
      for (const auto& part : words_of(kind)) w[part] = part;
    for (const auto& c : categories()) w[c] = c;
    w["spray"] = "spray";  // "spray bottle"
    w["doll"] = "doll";    // "bear doll"
    w["mug"] = "cup";
    w["tumbler"] = "glass";
    for (const auto& c : colours()) w[c] = c;
    w["grey"] = w["grayish"] = w["greyish"] = "gray";
    w["reddish"] = "red";
    w["bluish"] = w["blueish"] = "blue";
    w["greenish"] = "green";
    w["yellowish"] = "yellow";
    w["pinkish"] = "pink";
    w["purplish"] = "purple";
    w["brownish"] = "brown";
    w["small"] = w["little"] = w["tiny"] = "small";
    w["big"] = w["large"] = w["huge"] = "big";
    for (const auto& f : furniture_kinds()) w[f] = f;
    w["shelves"] = w["bookshelf"] = w["rack"] = "shelf";
    w["cart"] = w["trolley"] = "wagon";
    w["cupboard"] = "cabinet";
    w["couch"] = "sofa";
    w["wooden"] = w["wood"] = "wooden";
    w["metal"] = w["metallic"] = w["steel"] = "metal";
    w["left-hand"] = w["leftmost"] = w["left-side"] = "left-hand";
    w["right-hand"] = w["rightmost"] = w["right-side"] = "right-hand";
    w["left"] = "left";
    w["right"] = "right";
    w["hand"] = "hand";
    w["side"] = "side";
    w["top"] = w["upper"] = w["uppermost"] = w["highest"] = w["first"] = "top";
    w["second"] = w["2nd"] = "second";
    w["third"] = w["3rd"] = "third";
    w["bottom"] = w["lower"] = w["lowest"] = w["lowermost"] = "bottom";
    w["middle"] = w["centre"] = w["center"] = "middle";
    w["level"] = w["tier"] = w["layer"] = "level";
    w["next"] = "next";
    w["beside"] = w["besides"] = w["near"] = w["nearby"] = "beside";
    w["between"] = "between";
    w["above"] = w["over"] = "above";
    w["below"] = w["under"] = w["underneath"] = w["beneath"] = "below";
    w["same"] = "same";
    w["height"] = "level";
    return w;
  }();
  return m;
}

// Typos a reader recognises at a glance: the simulated labelers' (labeler_typos()) and a few
// more. A typo maps to the word it misspells.
const std::map<std::string, std::string>& known_typos() {
  static const std::map<std::string, std::string> m = [] {
    std::map<std::string, std::string> typos = {
        {"greyis", "gray"}, {"shelve", "shelf"}, {"metl", "metal"}, {"blu", "blue"},
        {"pnik", "pink"},   {"bokk", "book"},    {"sofà", "sofa"},  {"nxt", "next"},
    };
    for (const auto& [word, misspellings] : labeler_typos())
      for (const auto& typo : misspellings) typos[typo] = word;
    return typos;
  }();
  return m;
}

const std::set<std::string>& stopwords() {
  static const std::set<std::string> s = {
      "the",   "and",   "that",   "this",   "with",    "from",     "take",  "bring",   "fetch",
      "grab",  "want",  "please", "could",  "would",   "give",     "pick",  "have",    "there",
      "where", "which", "what",   "then",   "them",    "they",     "into",  "onto",    "some",
      "item",  "thing", "object", "placed", "sitting", "standing", "lying", "located", "put",
      "find",  "hand",  "side",   "robot",  "room",    "kind",     "like",  "also",    "just"};
  return s;
}

int osa_distance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  if (n > m + 1 || m > n + 1) return 2;
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

// Canonical form of one word, or "" for a word outside the vocabulary.
std::string canonical(const std::string& w) {
  const auto& lex = lexicon();
  if (auto it = lex.find(w); it != lex.end()) return it->second;
  if (auto it = known_typos().find(w); it != known_typos().end()) {
    const auto jt = lex.find(it->second);
    return jt != lex.end() ? jt->second : it->second;
  }
  if (w.size() < 4 || stopwords().count(w)) return {};
  std::string best;
  int hits = 0;
  for (const auto& [word, canon] : lex) {
    if (word.size() < 4) continue;
    if (osa_distance(w, word) == 1) {
      if (hits == 0 || canon != best) ++hits;
      best = canon;
    }
  }
  return hits == 1 ? best : std::string{};
}

bool is_colour(const std::string& w) { return index_of(colours(), w) >= 0; }
bool is_size(const std::string& w) { return index_of(sizes(), w) >= 0; }
// Read after the colours: the finishes that are no colour ("wooden", "metal").
bool is_finish(const std::string& w) { return index_of(finishes(), w) >= 0; }
bool is_furniture(const std::string& w) { return index_of(furniture_kinds(), w) >= 0; }
bool is_level(const std::string& w) { return index_of(level_words(), w) >= 0; }

enum class Tok { kObject, kColour, kSize, kFurniture, kFinish, kSide, kLevel, kRelation, kWeakShelf };
struct Token {
  Tok type;
  std::string value;
  Relation relation = Relation::kNone;
};

// The normalised words of a sentence; reading past the end gives "".
class Words {
 public:
  explicit Words(std::vector<std::string> words) : words_(std::move(words)) {}
  std::size_t size() const { return words_.size(); }
  const std::string& at(std::size_t i) const {
    static const std::string none;
    return i < words_.size() ? words_[i] : none;
  }
  // True when word i is one of `options`, in the lexicon or not ("of" is not).
  bool raw_is(std::size_t i, std::initializer_list<const char*> options) const {
    const std::string& w = at(i);
    for (const char* o : options)
      if (w == o || w == std::string("?") + o) return true;
    return false;
  }

 private:
  std::vector<std::string> words_;
};

// Reads an object noun at word i, joining multi-word kinds ("teddy bear", "toy car",
// "spray bottle") and moving i to their last word. False when word i names no object; true
// also for the words that only look like one ("can you ...", "toy" before a kind).
bool read_object(const Words& words, std::size_t& i, std::vector<Token>& toks) {
  const std::string& w = words.at(i);
  const auto next_is = [&](std::initializer_list<const char*> options) {
    for (const char* o : options)
      if (words.at(i + 1) == o) return true;
    return false;
  };
  if (w == "teddy" || w == "bear" || w == "doll") {
    while (next_is({"bear", "doll", "teddy"})) ++i;
    toks.push_back({Tok::kObject, "teddy bear"});
  } else if (w == "toy") {
    if (next_is({"car"})) {
      ++i;
      toks.push_back({Tok::kObject, "toy car"});
    } else if (!next_is({"duck", "bear", "teddy", "ball"})) {  // "toy duck": the next noun names the kind
      toks.push_back({Tok::kObject, "toy"});
    }
  } else if (w == "car") {
    toks.push_back({Tok::kObject, "toy car"});
  } else if (w == "rubber" || w == "duck") {
    if (w == "rubber" && next_is({"duck"})) ++i;
    toks.push_back({Tok::kObject, "rubber duck"});
  } else if (w == "spray" || w == "sprayer") {
    if (next_is({"bottle"})) ++i;
    toks.push_back({Tok::kObject, "sprayer"});
  } else if (w == "can") {
    if (!words.raw_is(i + 1, {"you", "i", "we", "u"}))
      toks.push_back({Tok::kObject, "can"});  // "can you get me"
  } else if (is_category(w) || index_of(object_kinds(), w) >= 0) {
    toks.push_back({Tok::kObject, w});
  } else {
    return false;
  }
  return true;
}

// "left" or "right" at word i: a relation ("left of the cup", "to the right-hand side of"),
// the side of the furniture named next ("the left side table") or of the one just named
// ("the table on the left").
void read_left_right(const Words& words, std::size_t& i, std::vector<Token>& toks) {
  const std::string& w = words.at(i);
  const Relation rel = w == "left" ? Relation::kLeftOf : Relation::kRightOf;
  const std::size_t j = i + 1;
  if (words.at(j) == "hand" || words.at(j) == "side") {
    if (words.at(j + 1) == "of" || words.raw_is(j + 1, {"of"})) {
      toks.push_back({Tok::kRelation, w, rel});
      i = j + 1;
    } else {
      toks.push_back({Tok::kSide, w});
      i = j;
    }
  } else if (words.raw_is(j, {"of"})) {
    toks.push_back({Tok::kRelation, w, rel});
    i = j;
  } else {
    toks.push_back({Tok::kSide, w + "#post"});
  }
}

// Relation words that stand alone.
const std::map<std::string, Relation>& relation_words() {
  static const std::map<std::string, Relation> m = {{"next", Relation::kNextTo},
                                                    {"beside", Relation::kNextTo},
                                                    {"between", Relation::kBetween},
                                                    {"above", Relation::kAbove},
                                                    {"below", Relation::kBelow}};
  return m;
}

// The tokens of a sentence's words; words outside the vocabulary go to `unknown`.
std::vector<Token> tokenise(const Words& words, std::vector<std::string>& unknown) {
  std::vector<Token> toks;
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string& w = words.at(i);
    if (w[0] == '?') {
      const std::string bare = w.substr(1);
      if (!stopwords().count(bare) && bare.size() > 2) unknown.push_back(bare);
      continue;
    }
    if (read_object(words, i, toks)) continue;
    if (is_colour(w)) {
      toks.push_back({Tok::kColour, w});
    } else if (is_size(w)) {
      toks.push_back({Tok::kSize, w});
    } else if (is_finish(w)) {
      toks.push_back({Tok::kFinish, w});
    } else if (w == "left-hand" || w == "right-hand") {
      toks.push_back({Tok::kSide, w == "left-hand" ? "left" : "right"});
    } else if (w == "left" || w == "right") {
      read_left_right(words, i, toks);
    } else if (const auto r = relation_words().find(w); r != relation_words().end()) {
      toks.push_back({Tok::kRelation, w, r->second});
    } else if (w == "same") {
      if (words.at(i + 1) == "level" || words.at(i + 1) == "shelf") ++i;
      toks.push_back({Tok::kRelation, w, Relation::kSameLevel});
    } else if (is_level(w)) {
      toks.push_back({Tok::kLevel, w});
      if (words.at(i + 1) == "shelf") {
        ++i;
        toks.push_back({Tok::kWeakShelf, "shelf"});
      }
    } else if (is_furniture(w)) {
      toks.push_back({Tok::kFurniture, w});
    }
    // "level", "hand", "side" alone carry nothing
  }
  return toks;
}

// Reads tokens left to right into a Description. Colour, size, finish and side wait for the
// noun they qualify; the first object is the target, the next the landmarks of a relation.
class Reader {
 public:
  void read(const Token& t) {
    switch (t.type) {
      case Tok::kColour:
        colour_ = t.value;
        break;
      case Tok::kSize:
        size_ = t.value;
        break;
      case Tok::kFinish:
        finish_ = t.value;
        break;
      case Tok::kLevel:
        res_.description.level = t.value;
        break;
      case Tok::kWeakShelf:
        weak_shelf_ = true;
        break;
      case Tok::kSide:
        read_side(t.value);
        break;
      case Tok::kRelation:
        if (res_.description.relation == Relation::kNone) {
          res_.description.relation = t.relation;
          landmarks_wanted_ = t.relation == Relation::kBetween ? 2 : 1;
        }
        break;
      case Tok::kObject:
        read_object_phrase(t.value);
        break;
      case Tok::kFurniture:
        read_furniture(t.value);
        break;
    }
  }

  ParseResult finish() && {
    Description& d = res_.description;
    if (weak_shelf_ && !have_source_) d.source = SourcePhrase{"shelf", "", ""};
    if (d.relation != Relation::kNone && d.landmarks.size() != (d.relation == Relation::kBetween ? 2u : 1u)) {
      res_.error = std::string("relation '") + relation_name(d.relation) + "' without its landmark";
      d.relation = Relation::kNone;
      d.landmarks.clear();
    }
    if (!have_target_) {
      res_.error = "no object kind named";
      res_.ok = false;
      return std::move(res_);
    }
    if (several_objects_ && res_.error.empty()) res_.error = "names several objects without relating them";
    res_.ok = res_.error.empty();
    return std::move(res_);
  }

  ParseResult& result() { return res_; }

 private:
  void read_side(const std::string& value) {
    Description& d = res_.description;
    if (value.ends_with("#post")) {
      if (have_source_ && d.source.side.empty()) d.source.side = value.substr(0, value.size() - 5);
    } else {
      side_ = value;
    }
  }

  void read_object_phrase(const std::string& kind) {
    Description& d = res_.description;
    ObjectPhrase p{kind, colour_, size_};
    colour_.clear();
    size_.clear();
    if (landmarks_wanted_ > 0) {
      d.landmarks.push_back(p);
      --landmarks_wanted_;
    } else if (!have_target_) {
      d.target = p;
      have_target_ = true;
    } else {
      several_objects_ = true;
    }
  }

  void read_furniture(const std::string& kind) {
    Description& d = res_.description;
    if (landmarks_wanted_ > 0 && d.landmarks.empty()) {
      // "next to the sofa": a relation to furniture is read as the source
      d.relation = Relation::kNone;
      landmarks_wanted_ = 0;
    }
    std::string fin = finish_.empty() ? colour_ : finish_;
    if (!have_source_) {
      d.source = SourcePhrase{kind, fin, side_};
      have_source_ = true;
    } else if (d.source.kind == kind) {
      if (d.source.finish.empty()) d.source.finish = fin;
      if (d.source.side.empty()) d.source.side = side_;
    } else {
      res_.error = "names two pieces of furniture (" + d.source.kind + ", " + kind + ")";
    }
    finish_.clear();
    side_.clear();
    if (!fin.empty() && fin == colour_) colour_.clear();
  }

  ParseResult res_;
  bool have_target_ = false;
  bool have_source_ = false;
  bool weak_shelf_ = false;
  bool several_objects_ = false;
  int landmarks_wanted_ = 0;
  std::string colour_, size_, finish_, side_;
};

}  // namespace

std::vector<std::string> normalise_words(std::string_view sentence) {
  std::string s;
  s.reserve(sentence.size());
  for (std::size_t i = 0; i < sentence.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(sentence[i]);
    if (c == '\'' || c == 0xE2) {  // "wagon's" -> "wagon"; skip a typographic apostrophe
      if (c == 0xE2 && i + 2 < sentence.size()) i += 2;
      if (i + 1 < sentence.size() && sentence[i + 1] == 's') ++i;
      s.push_back(' ');
    } else if (std::isalnum(c) || c == '-' || c >= 0x80) {
      s.push_back(static_cast<char>(std::tolower(c)));
    } else {
      s.push_back(' ');
    }
  }
  std::vector<std::string> raw, out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && s[i] == ' ') ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ') ++j;
    if (j > i) raw.push_back(s.substr(i, j - i));
    i = j;
  }
  for (const auto& w : raw) {
    std::string trimmed = w;
    while (!trimmed.empty() && trimmed.front() == '-') trimmed.erase(trimmed.begin());
    while (!trimmed.empty() && trimmed.back() == '-') trimmed.pop_back();
    if (trimmed.empty()) continue;
    const std::string c = canonical(trimmed);
    out.push_back(c.empty() ? "?" + trimmed : c);
  }
  return out;
}

ParseResult parse_instruction(std::string_view sentence) {
  Reader reader;
  const auto toks = tokenise(Words(normalise_words(sentence)), reader.result().unknown_words);
  for (const auto& t : toks) reader.read(t);
  return std::move(reader).finish();
}

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kUnique:
      return "unique";
    case Outcome::kAmbiguous:
      return "ambiguous";
    case Outcome::kPicksOutNothing:
      return "picks_out_nothing";
    case Outcome::kNamesAnotherObject:
      return "names_another_object";
    case Outcome::kUnparsed:
      return "unparsed";
  }
  return "unparsed";
}

ReferentialResult check_reference(const SceneGraph& graph, int target_id, std::string_view sentence) {
  graph.object(target_id);  // throws on an unknown target
  ReferentialResult r;
  const ParseResult p = parse_instruction(sentence);
  r.parsed = p.description;
  if (!p.ok) {
    r.reason = "unparsed: " + p.error;
    if (p.description.target.kind.empty()) return r;
  }
  r.candidates = evaluate(graph, p.description);
  if (!p.ok) return r;
  const bool has_target =
      std::find(r.candidates.begin(), r.candidates.end(), target_id) != r.candidates.end();
  if (r.candidates.empty()) {
    r.outcome = Outcome::kPicksOutNothing;
    r.reason = "picks out nothing";
  } else if (!has_target) {
    r.outcome = Outcome::kNamesAnotherObject;
    r.reason = "picks out object " + std::to_string(r.candidates.front()) + ", not the target";
  } else if (r.candidates.size() > 1) {
    r.outcome = Outcome::kAmbiguous;
    r.reason = "ambiguous: " + std::to_string(r.candidates.size()) + " candidates";
  } else {
    r.passes = true;
    r.outcome = Outcome::kUnique;
    r.reason = "unique";
  }
  return r;
}

}  // namespace aben::sim
