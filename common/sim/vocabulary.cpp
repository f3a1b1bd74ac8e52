#include "aben/sim/vocabulary.hpp"

#include <map>

namespace aben::sim {

const std::vector<std::string>& object_kinds() {
  static const std::vector<std::string> k = {
      "bottle",     "can",     "cup",  "glass",       "bowl", "apple", "banana", "lemon",
      "teddy bear", "toy car", "ball", "rubber duck", "box",  "book",  "sponge", "sprayer"};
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
  static const std::map<std::string, std::vector<std::string>, std::less<>> m = {
      {"bottle", {"green", "blue", "white", "brown", "red"}},
      {"can", {"red", "blue", "green", "yellow", "gray"}},
      {"cup", {"red", "blue", "white", "pink", "yellow", "green", "black"}},
      {"glass", {"blue", "green", "pink", "purple", "gray"}},
      {"bowl", {"white", "red", "blue", "green", "yellow", "black"}},
      {"apple", {"red", "green", "yellow"}},
      {"banana", {"yellow", "green"}},
      {"lemon", {"yellow", "green"}},
      {"teddy bear", {"brown", "white", "pink", "gray", "yellow"}},
      {"toy car", {"red", "blue", "yellow", "green", "black"}},
      {"ball", {"red", "blue", "yellow", "green", "white", "pink"}},
      {"rubber duck", {"yellow", "pink", "blue"}},
      {"box", {"brown", "white", "red", "blue", "green"}},
      {"book", {"red", "blue", "green", "black", "yellow", "purple"}},
      {"sponge", {"yellow", "green", "pink", "blue"}},
      {"sprayer", {"white", "blue", "green", "pink", "purple"}},
  };
  static const std::vector<std::string> none;
  const auto it = m.find(kind);
  return it == m.end() ? none : it->second;
}

std::string category_of(std::string_view kind) {
  if (kind == "apple" || kind == "banana" || kind == "lemon") return "fruit";
  if (kind == "teddy bear" || kind == "toy car" || kind == "ball" || kind == "rubber duck") return "toy";
  return {};
}

int index_of(const std::vector<std::string>& list, std::string_view label) {
  for (std::size_t i = 0; i < list.size(); ++i)
    if (list[i] == label) return static_cast<int>(i);
  return -1;
}

}  // namespace aben::sim
