#include "aben/sim/referential.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include "aben/sim/vocabulary.hpp"

namespace aben::sim {
namespace {

// Every word the reader knows, mapped to its canonical form. Multi-word kinds are joined
// later from their parts ("teddy" "bear").
const std::map<std::string, std::string>& lexicon() {
  static const std::map<std::string, std::string> m = [] {
    std::map<std::string, std::string> w;
    for (const char* s : {"bottle", "can",    "cup",     "glass", "bowl", "apple",  "banana", "lemon",
                          "teddy",  "bear",   "toy",     "car",   "ball", "rubber", "duck",   "box",
                          "book",   "sponge", "sprayer", "spray", "doll", "fruit"})
      w[s] = s;
    w["mug"] = "cup";
    w["tumbler"] = "glass";
    w["sprayer"] = "sprayer";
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

// Typos of the simulator's labelers (and a few more) a reader recognises at a glance.
const std::map<std::string, std::string>& known_typos() {
  static const std::map<std::string, std::string> m = {
      {"grean", "green"},      {"gren", "green"},     {"yelow", "yellow"},   {"yello", "yellow"},
      {"botle", "bottle"},     {"bottel", "bottle"},  {"glas", "glass"},     {"bananna", "banana"},
      {"beetween", "between"}, {"betwen", "between"}, {"purpel", "purple"},  {"grayis", "gray"},
      {"greyis", "gray"},      {"tedy", "teddy"},     {"aple", "apple"},     {"lemmon", "lemon"},
      {"ruber", "rubber"},     {"balck", "black"},    {"tabel", "table"},    {"wagen", "wagon"},
      {"cabinett", "cabinet"}, {"spunge", "sponge"},  {"sprayr", "sprayer"}, {"shelve", "shelf"},
      {"bown", "brown"},       {"wodden", "wooden"},  {"metl", "metal"},     {"blu", "blue"},
      {"pnik", "pink"},        {"bokk", "book"},      {"sofà", "sofa"},      {"nxt", "next"},
  };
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
bool is_furniture(const std::string& w) { return index_of(furniture_kinds(), w) >= 0; }
bool is_level(const std::string& w) {
  return w == "top" || w == "second" || w == "third" || w == "bottom" || w == "middle";
}

enum class Tok { kObject, kColour, kSize, kFurniture, kFinish, kSide, kLevel, kRelation, kWeakShelf };
struct Token {
  Tok type;
  std::string value;
  Relation relation = Relation::kNone;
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
  ParseResult res;
  const auto words = normalise_words(sentence);
  auto at = [&](std::size_t i) -> const std::string& {
    static const std::string none;
    return i < words.size() ? words[i] : none;
  };
  auto raw_is = [&](std::size_t i, std::initializer_list<const char*> options) {
    const std::string& w = at(i);
    for (const char* o : options)
      if (w == o || w == std::string("?") + o) return true;
    return false;
  };

  std::vector<Token> toks;
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string& w = words[i];
    if (w[0] == '?') {
      const std::string bare = w.substr(1);
      if (!stopwords().count(bare) && bare.size() > 2) res.unknown_words.push_back(bare);
      continue;
    }
    if (w == "teddy" || w == "bear" || w == "doll") {
      while (at(i + 1) == "bear" || at(i + 1) == "doll" || at(i + 1) == "teddy") ++i;
      toks.push_back({Tok::kObject, "teddy bear"});
    } else if (w == "toy") {
      if (at(i + 1) == "car") {
        ++i;
        toks.push_back({Tok::kObject, "toy car"});
      } else if (at(i + 1) == "duck" || at(i + 1) == "bear" || at(i + 1) == "teddy" || at(i + 1) == "ball") {
        continue;  // "toy duck": the next noun names the kind
      } else {
        toks.push_back({Tok::kObject, "toy"});
      }
    } else if (w == "car") {
      toks.push_back({Tok::kObject, "toy car"});
    } else if (w == "rubber" || w == "duck") {
      if (w == "rubber" && at(i + 1) == "duck") ++i;
      toks.push_back({Tok::kObject, "rubber duck"});
    } else if (w == "spray" || w == "sprayer") {
      if (at(i + 1) == "bottle") ++i;
      toks.push_back({Tok::kObject, "sprayer"});
    } else if (w == "can") {
      if (raw_is(i + 1, {"you", "i", "we", "u"})) continue;  // "can you get me ..."
      toks.push_back({Tok::kObject, "can"});
    } else if (w == "fruit") {
      toks.push_back({Tok::kObject, "fruit"});
    } else if (index_of(object_kinds(), w) >= 0) {
      toks.push_back({Tok::kObject, w});
    } else if (is_colour(w)) {
      toks.push_back({Tok::kColour, w});
    } else if (w == "small" || w == "big") {
      toks.push_back({Tok::kSize, w});
    } else if (w == "wooden" || w == "metal") {
      toks.push_back({Tok::kFinish, w});
    } else if (w == "left-hand" || w == "right-hand") {
      toks.push_back({Tok::kSide, w == "left-hand" ? "left" : "right"});
    } else if (w == "left" || w == "right") {
      std::size_t j = i + 1;
      if (at(j) == "hand" || at(j) == "side") {
        if (at(j + 1) == "of" || raw_is(j + 1, {"of"})) {
          toks.push_back({Tok::kRelation, w, w == "left" ? Relation::kLeftOf : Relation::kRightOf});
          i = j + 1;
        } else {
          toks.push_back({Tok::kSide, w});
          i = j;
        }
      } else if (raw_is(j, {"of"})) {
        toks.push_back({Tok::kRelation, w, w == "left" ? Relation::kLeftOf : Relation::kRightOf});
        i = j;
      } else {
        // "the table on the left": a side of the furniture just named
        toks.push_back({Tok::kSide, w + "#post"});
      }
    } else if (w == "next" || w == "beside") {
      toks.push_back({Tok::kRelation, w, Relation::kNextTo});
    } else if (w == "between") {
      toks.push_back({Tok::kRelation, w, Relation::kBetween});
    } else if (w == "above") {
      toks.push_back({Tok::kRelation, w, Relation::kAbove});
    } else if (w == "below") {
      toks.push_back({Tok::kRelation, w, Relation::kBelow});
    } else if (w == "same") {
      if (at(i + 1) == "level" || at(i + 1) == "shelf") ++i;
      toks.push_back({Tok::kRelation, w, Relation::kSameLevel});
    } else if (is_level(w)) {
      toks.push_back({Tok::kLevel, w});
      if (at(i + 1) == "shelf") {
        ++i;
        toks.push_back({Tok::kWeakShelf, "shelf"});
      }
    } else if (is_furniture(w)) {
      toks.push_back({Tok::kFurniture, w});
    }
    // "level", "hand", "side" alone carry nothing
  }

  Description& d = res.description;
  bool have_target = false;
  bool have_source = false;
  bool weak_shelf = false;
  int landmarks_wanted = 0;
  std::string colour, size, finish, side;
  bool several_objects = false;
  for (const auto& t : toks) {
    switch (t.type) {
      case Tok::kColour:
        colour = t.value;
        break;
      case Tok::kSize:
        size = t.value;
        break;
      case Tok::kFinish:
        finish = t.value;
        break;
      case Tok::kLevel:
        d.level = t.value;
        break;
      case Tok::kWeakShelf:
        weak_shelf = true;
        break;
      case Tok::kSide:
        if (t.value.ends_with("#post")) {
          if (have_source && d.source.side.empty()) d.source.side = t.value.substr(0, t.value.size() - 5);
        } else {
          side = t.value;
        }
        break;
      case Tok::kRelation:
        if (d.relation == Relation::kNone) {
          d.relation = t.relation;
          landmarks_wanted = t.relation == Relation::kBetween ? 2 : 1;
        }
        break;
      case Tok::kObject: {
        ObjectPhrase p{t.value, colour, size};
        colour.clear();
        size.clear();
        if (landmarks_wanted > 0) {
          d.landmarks.push_back(p);
          --landmarks_wanted;
        } else if (!have_target) {
          d.target = p;
          have_target = true;
        } else {
          several_objects = true;
        }
        break;
      }
      case Tok::kFurniture: {
        if (landmarks_wanted > 0 && d.landmarks.empty()) {
          // "next to the sofa": a relation to furniture is read as the source
          d.relation = Relation::kNone;
          landmarks_wanted = 0;
        }
        std::string fin = finish.empty() ? colour : finish;
        if (!have_source) {
          d.source = SourcePhrase{t.value, fin, side};
          have_source = true;
        } else if (d.source.kind == t.value) {
          if (d.source.finish.empty()) d.source.finish = fin;
          if (d.source.side.empty()) d.source.side = side;
        } else {
          res.error = "names two pieces of furniture (" + d.source.kind + ", " + t.value + ")";
        }
        finish.clear();
        side.clear();
        if (!fin.empty() && fin == colour) colour.clear();
        break;
      }
    }
  }
  if (weak_shelf && !have_source) d.source = SourcePhrase{"shelf", "", ""};
  if (d.relation != Relation::kNone && d.landmarks.size() != (d.relation == Relation::kBetween ? 2u : 1u)) {
    res.error = std::string("relation '") + relation_name(d.relation) + "' without its landmark";
    d.relation = Relation::kNone;
    d.landmarks.clear();
  }
  if (!have_target) {
    res.error = "no object kind named";
    res.ok = false;
    return res;
  }
  if (several_objects && res.error.empty()) res.error = "names several objects without relating them";
  res.ok = res.error.empty();
  return res;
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
    r.reason = "picks out nothing";
  } else if (!has_target) {
    r.reason = "picks out object " + std::to_string(r.candidates.front()) + ", not the target";
  } else if (r.candidates.size() > 1) {
    r.reason = "ambiguous: " + std::to_string(r.candidates.size()) + " candidates";
  } else {
    r.passes = true;
    r.reason = "unique";
  }
  return r;
}

}  // namespace aben::sim
