#include "aben/sim/vocabulary.hpp"

#include <algorithm>
#include <map>

namespace aben::sim {
namespace {

// The one table of object kinds: the other lists and look-ups of this file derive from it.
struct KindEntry {
  std::string kind;
  std::string category;  // "" when the kind has none
  std::vector<std::string> colours;
};

const std::vector<KindEntry>& kind_table() {
  static const std::vector<KindEntry> t = {
      {"bottle", "", {"green", "blue", "white", "brown", "red"}},
      {"can", "", {"red", "blue", "green", "yellow", "gray"}},
      {"cup", "", {"red", "blue", "white", "pink", "yellow", "green", "black"}},
      {"glass", "", {"blue", "green", "pink", "purple", "gray"}},
      {"bowl", "", {"white", "red", "blue", "green", "yellow", "black"}},
      {"apple", "fruit", {"red", "green", "yellow"}},
      {"banana", "fruit", {"yellow", "green"}},
      {"lemon", "fruit", {"yellow", "green"}},
      {"teddy bear", "toy", {"brown", "white", "pink", "gray", "yellow"}},
      {"toy car", "toy", {"red", "blue", "yellow", "green", "black"}},
      {"ball", "toy", {"red", "blue", "yellow", "green", "white", "pink"}},
      {"rubber duck", "toy", {"yellow", "pink", "blue"}},
      {"box", "", {"brown", "white", "red", "blue", "green"}},
      {"book", "", {"red", "blue", "green", "black", "yellow", "purple"}},
      {"sponge", "", {"yellow", "green", "pink", "blue"}},
      {"sprayer", "", {"white", "blue", "green", "pink", "purple"}},
  };
  return t;
}

const KindEntry* find_kind(std::string_view kind) {
  for (const auto& e : kind_table())
    if (e.kind == kind) return &e;
  return nullptr;
}

// One column of the kind table, in table order.
std::vector<std::string> kind_column(std::string KindEntry::*field) {
  std::vector<std::string> out;
  for (const auto& e : kind_table()) out.push_back(e.*field);
  return out;
}

}  // namespace

const std::vector<std::string>& object_kinds() {
  static const std::vector<std::string> k = kind_column(&KindEntry::kind);
  return k;
}

const std::vector<std::string>& colours() {
  static const std::vector<std::string> k = {"red",   "green", "blue",   "yellow", "white",
                                             "black", "pink",  "purple", "gray",   "brown"};
  return k;
}

const std::vector<std::string>& sizes() {
  static const std::vector<std::string> k = {"small", "big"};
  return k;
}

const std::vector<std::string>& furniture_kinds() {
  static const std::vector<std::string> k = {"shelf", "wagon", "table", "desk", "cabinet", "sofa"};
  return k;
}

const std::vector<std::string>& finishes() {
  static const std::vector<std::string> k = {"wooden", "metal", "white", "black", "gray",
                                             "blue",   "red",   "green", "brown"};
  return k;
}

const std::vector<std::string>& colours_of(std::string_view kind) {
  static const std::vector<std::string> none;
  const KindEntry* e = find_kind(kind);
  return e ? e->colours : none;
}

std::string category_of(std::string_view kind) {
  const KindEntry* e = find_kind(kind);
  return e ? e->category : std::string();
}

const std::vector<std::string>& categories() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> out;
    for (const auto& c : kind_column(&KindEntry::category))
      if (!c.empty() && index_of(out, c) < 0) out.push_back(c);
    return out;
  }();
  return k;
}

const std::map<std::string, std::vector<std::string>>& labeler_typos() {
  static const std::map<std::string, std::vector<std::string>> m = {
      {"green", {"grean", "gren"}},
      {"yellow", {"yelow", "yello"}},
      {"bottle", {"botle", "bottel"}},
      {"glass", {"glas"}},
      {"banana", {"bananna"}},
      {"between", {"beetween", "betwen"}},
      {"purple", {"purpel"}},
      {"grayish", {"grayis"}},
      {"teddy", {"tedy"}},
      {"apple", {"aple"}},
      {"lemon", {"lemmon"}},
      {"rubber", {"ruber"}},
      {"black", {"balck"}},
      {"table", {"tabel"}},
      {"wagon", {"wagen"}},
      {"cabinet", {"cabinett"}},
      {"sponge", {"spunge"}},
      {"sprayer", {"sprayr"}},
      {"wooden", {"wodden"}},
      {"brown", {"bown"}},
  };
  return m;
}

bool is_category(std::string_view word) { return index_of(categories(), word) >= 0; }

int index_of(const std::vector<std::string>& list, std::string_view label) {
  for (std::size_t i = 0; i < list.size(); ++i)
    if (list[i] == label) return static_cast<int>(i);
  return -1;
}

}  // namespace aben::sim
