#include "aben/sim/instruction_writer.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

#include "aben/sim/referential.hpp"
#include "aben/sim/vocabulary.hpp"

namespace aben::sim {
namespace {

std::string level_word(const Furniture& f, int level, bool middle_ok) {
  if (f.levels < 2) return {};
  if (level == 0) return "top";
  if (level == f.levels - 1) return "bottom";
  if (level == 1) return (middle_ok && f.levels == 3) ? "middle" : "second";
  if (level == 2) return "third";
  return {};
}

std::vector<ObjectPhrase> phrases_for(const Object& o, bool with_size) {
  std::vector<ObjectPhrase> out;
  std::vector<std::string> kinds = {o.kind};
  if (const auto c = category_of(o.kind); !c.empty()) kinds.push_back(c);
  for (const auto& k : kinds)
    for (const std::string& colour : {std::string(), o.colour})
      for (const std::string& size :
           with_size ? std::vector<std::string>{"", o.size} : std::vector<std::string>{""})
        out.push_back(ObjectPhrase{k, colour, size});
  return out;
}

// A category noun ("fruit", "toy") is vaguer than the kind: it costs one attribute.
int phrase_cost(const ObjectPhrase& p) {
  return (p.colour.empty() ? 0 : 1) + (p.size.empty() ? 0 : 1) + (is_category(p.kind) ? 1 : 0);
}

}  // namespace

int description_cost(const Description& d) {
  int c = phrase_cost(d.target);
  if (!d.source.kind.empty()) c += 1 + (d.source.finish.empty() ? 0 : 1) + (d.source.side.empty() ? 0 : 1);
  if (!d.level.empty()) c += 1;
  if (d.relation != Relation::kNone) {
    c += d.relation == Relation::kBetween ? 3 : 2;
    for (const auto& l : d.landmarks) c += phrase_cost(l);
  }
  return c;
}

std::vector<Description> unique_descriptions(const SceneGraph& g, int target_id) {
  const Object& t = g.object(target_id);
  const Furniture& f = g.furniture_of(t.furniture);

  std::vector<SourcePhrase> sources = {SourcePhrase{}, SourcePhrase{f.kind, "", ""},
                                       SourcePhrase{f.kind, f.finish, ""}};
  if (const auto side = g.side_of(f.id); side == "left" || side == "right")
    sources.push_back(SourcePhrase{f.kind, "", side});
  std::vector<std::string> levels = {""};
  if (const auto lw = level_word(f, t.level, false); !lw.empty()) levels.push_back(lw);

  struct Rel {
    Relation r;
    std::vector<ObjectPhrase> landmarks;
  };
  std::vector<Rel> rels = {Rel{Relation::kNone, {}}};
  auto landmark_phrases = [](const Object& l) {
    return std::vector<ObjectPhrase>{ObjectPhrase{l.kind, "", ""}, ObjectPhrase{l.kind, l.colour, ""}};
  };
  const Object* left = nullptr;
  const Object* right = nullptr;
  for (const auto& l : g.objects) {
    if (l.id == t.id) continue;
    for (Relation r : {Relation::kNextTo, Relation::kLeftOf, Relation::kRightOf, Relation::kAbove,
                       Relation::kBelow, Relation::kSameLevel}) {
      if (!related(g, t, r, l)) continue;
      if (r == Relation::kSameLevel && std::abs(l.order - t.order) == 1)
        continue;  // "next to" says it better
      for (const auto& p : landmark_phrases(l)) rels.push_back(Rel{r, {p}});
    }
    if (related(g, t, Relation::kLeftOf, l)) right = &l;
    if (related(g, t, Relation::kRightOf, l)) left = &l;
  }
  if (left && right)
    for (const auto& a : landmark_phrases(*left))
      for (const auto& b : landmark_phrases(*right)) rels.push_back(Rel{Relation::kBetween, {a, b}});

  std::vector<Description> out;
  std::set<std::string> seen;
  for (const auto& tp : phrases_for(t, true))
    for (const auto& s : sources)
      for (const auto& lv : levels)
        for (const auto& rel : rels) {
          Description d{tp, s, lv, rel.r, rel.landmarks};
          const auto c = evaluate(g, d);
          if (c.size() == 1 && c[0] == target_id) out.push_back(std::move(d));
        }
  std::stable_sort(out.begin(), out.end(), [](const Description& a, const Description& b) {
    return description_cost(a) < description_cost(b);
  });
  return out;
}

bool needs_relation(const SceneGraph& g, int target_id) {
  const auto all = unique_descriptions(g, target_id);
  if (all.empty()) return false;
  for (const auto& d : all)
    if (d.relation == Relation::kNone) return false;
  return true;
}

bool type_ambiguous(const SceneGraph& g, int target_id) {
  const Object& t = g.object(target_id);
  int same = 0;
  for (const auto& o : g.objects) same += o.kind == t.kind ? 1 : 0;
  return same > 1;
}

namespace {

std::string kind_word(const std::string& kind, int style, Rng& rng) {
  if (style == 1 && kind == "cup" && rng.bernoulli(0.5)) return "mug";
  if (style == 2 && kind == "teddy bear" && rng.bernoulli(0.5)) return "bear doll";
  if (style == 2 && kind == "sprayer" && rng.bernoulli(0.5)) return "spray bottle";
  if (style == 0 && kind == "glass" && rng.bernoulli(0.3)) return "tumbler glass";
  return kind;
}

std::string furniture_word(const std::string& kind, int style, Rng& rng) {
  if (style == 2 && kind == "wagon" && rng.bernoulli(0.4)) return "cart";
  if (style == 1 && kind == "sofa" && rng.bernoulli(0.4)) return "couch";
  if (style == 2 && kind == "cabinet" && rng.bernoulli(0.4)) return "cupboard";
  return kind;
}

std::string colour_word(const std::string& colour, int style, Rng& rng) {
  if (colour == "gray") {
    if (style == 1) return "grey";
    if (style == 2 && rng.bernoulli(0.5)) return "grayish";
  }
  return colour;
}

std::string size_word(const std::string& size, int style, Rng& rng) {
  if (size.empty()) return size;
  if (style == 1) return size == "small" ? "little" : "large";
  if (style == 2 && rng.bernoulli(0.3)) return size == "small" ? "tiny" : "large";
  return size;
}

std::string object_np(const ObjectPhrase& p, int style, Rng& rng, const char* article = "the") {
  std::string s = article;
  if (!p.size.empty()) s += " " + size_word(p.size, style, rng);
  if (!p.colour.empty()) s += " " + colour_word(p.colour, style, rng);
  s += " " + kind_word(p.kind, style, rng);
  return s;
}

std::string source_np(const SourcePhrase& p, int style, Rng& rng) {
  std::string s = "the";
  const bool post_side = !p.side.empty() && style == 2 && rng.bernoulli(0.5);
  if (!p.side.empty() && !post_side) s += " " + p.side + "-hand";
  if (!p.finish.empty()) s += " " + p.finish;
  s += " " + furniture_word(p.kind, style, rng);
  if (post_side) s += " on the " + p.side;
  return s;
}

std::string relation_phrase(const Description& d, int style, Rng& rng) {
  if (d.relation == Relation::kNone) return {};
  const auto L = [&](int i) { return object_np(d.landmarks[static_cast<std::size_t>(i)], style, rng); };
  switch (d.relation) {
    case Relation::kNextTo: {
      const char* v[] = {"next to", "beside", "near"};
      return std::string(v[style]) + " " + L(0);
    }
    case Relation::kLeftOf:
      return (style == 1 ? "left of " : "to the left of ") + L(0);
    case Relation::kRightOf:
      return (style == 1 ? "right of " : "to the right of ") + L(0);
    case Relation::kBetween:
      return "between " + L(0) + " and " + L(1);
    case Relation::kAbove:
      return (style == 2 ? "over " : "above ") + L(0);
    case Relation::kBelow:
      return (style == 1 ? "under " : "below ") + L(0);
    case Relation::kSameLevel:
      return "on the same level as " + L(0);
    case Relation::kNone:
      break;
  }
  return {};
}

std::string join(const std::vector<std::string>& parts) {
  std::string s;
  for (const auto& p : parts) {
    if (p.empty()) continue;
    if (!s.empty()) s += " ";
    s += p;
  }
  return s;
}

// A misspelling a human might make, for words of the sentence that have one.
std::string misspell(const std::string& sentence, Rng& rng) {
  std::vector<std::string> words;
  std::size_t i = 0;
  while (i <= sentence.size()) {
    const auto j = std::min(sentence.find(' ', i), sentence.size());
    words.push_back(sentence.substr(i, j - i));
    i = j + 1;
  }
  std::vector<std::size_t> candidates;
  for (std::size_t k = 0; k < words.size(); ++k)
    if (labeler_typos().count(words[k])) candidates.push_back(k);
  if (candidates.empty()) return sentence;
  const std::size_t k = rng.pick(candidates);
  words[k] = rng.pick(labeler_typos().at(words[k]));
  return join(words);
}

}  // namespace

std::string render_sentence(const Description& d, int style, Rng& rng) {
  const std::string np = object_np(d.target, style, rng, style == 0 && rng.bernoulli(0.2) ? "a" : "the");
  const std::string rel = relation_phrase(d, style, rng);
  const bool has_source = !d.source.kind.empty();
  std::string loc;  // "on the second level of the metal wagon"
  if (has_source && !d.level.empty()) {
    if (d.level == "top" && rng.bernoulli(0.4))
      loc = "on the top of " + source_np(d.source, style, rng);
    else
      loc = "on the " + d.level + " level of " + source_np(d.source, style, rng);
  } else if (has_source) {
    const char* preps[] = {"on", "from", "on"};
    loc = std::string(preps[style == 1 ? rng.uniform_int(0, 1) : 0]) + " " + source_np(d.source, style, rng);
  } else if (!d.level.empty()) {
    loc = "on the " + d.level + " level";
  }
  switch (style) {
    case 0: {
      const char* verbs[] = {"bring me", "fetch", "bring me", "please bring me"};
      return join({verbs[rng.uniform_int(0, 3)], np, rel, loc});
    }
    case 1: {
      if (has_source && rng.bernoulli(0.55)) {
        const std::string lv = d.level.empty() ? std::string() : "on the " + d.level + " level";
        return join({"go to", source_np(d.source, style, rng), "and take", np, rel, lv});
      }
      const char* verbs[] = {"grab", "take", "pick up"};
      return join({verbs[rng.uniform_int(0, 2)], np, rel, loc});
    }
    default: {
      const int v = rng.uniform_int(0, 2);
      if (v == 0) return join({"i want", np, rel.empty() ? "" : "that is", rel, loc});
      if (v == 1) return join({"can you get me", np, rel, loc});
      return join({"please get", np, rel, loc});
    }
  }
}

std::vector<std::string> write_references(const SceneGraph& g, int target_id, int count, Rng& rng,
                                          const WriterConfig& config) {
  return write_references(g, target_id, count, rng, config, unique_descriptions(g, target_id));
}

std::vector<std::string> write_references(const SceneGraph& g, int target_id, int count, Rng& rng,
                                          const WriterConfig& config, const std::vector<Description>& all) {
  if (count < 1 || count > 3) throw std::invalid_argument("write_references: count must be 1..3");
  std::vector<std::string> out;
  if (all.empty()) return out;
  const int min_cost = description_cost(all.front());
  const Furniture& f = g.furniture_of(g.object(target_id).furniture);
  std::vector<const Description*> used;
  for (int style = 0; style < count; ++style) {
    const bool over = rng.bernoulli(config.over_specification);
    const bool want_source = rng.bernoulli(config.source_rate);
    const int slack = over ? 3 : (style == 2 ? 2 : 1);
    std::vector<const Description*> pool;
    for (const auto& d : all)
      if (description_cost(d) <= min_cost + slack && std::find(used.begin(), used.end(), &d) == used.end())
        pool.push_back(&d);
    auto prefer = [&](auto pred) {
      std::vector<const Description*> p;
      for (const auto* d : pool)
        if (pred(*d)) p.push_back(d);
      if (!p.empty()) pool = std::move(p);
    };
    prefer([&](const Description& d) { return want_source == !d.source.kind.empty(); });
    if (style == 1 && f.levels > 1) prefer([](const Description& d) { return !d.level.empty(); });
    if (style == 1) prefer([](const Description& d) { return d.relation == Relation::kNone; });
    if (style == 2 && rng.bernoulli(0.6))
      prefer([](const Description& d) { return d.relation != Relation::kNone; });
    if (style == 0)
      prefer([&](const Description& d) { return description_cost(d) == description_cost(*pool.front()); });
    if (pool.empty()) {  // every description already used: reuse one, the sentence will differ
      for (const auto& d : all) pool.push_back(&d);
    }
    for (int attempt = 0; attempt < 12; ++attempt) {
      const Description* d = rng.pick(pool);
      std::string s = render_sentence(*d, style, rng);
      if (rng.bernoulli(config.misspelling_rate)) s = misspell(s, rng);
      if (std::find(out.begin(), out.end(), s) != out.end()) continue;
      if (!check_reference(g, target_id, s).passes) continue;  // never ship an ambiguous reference
      out.push_back(std::move(s));
      used.push_back(d);
      break;
    }
  }
  return out;
}

}  // namespace aben::sim
