#pragma once
// The closed vocabulary of the simulator: object kinds, colours, sizes, furniture kinds and
// finishes. The data set stores these lists; a label's id is its index in its list. This is
// the one source of the vocabulary: the renderer's tables, the instruction writer and the
// referential check look their kinds, colours and categories up here.
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace aben::sim {

// 16 everyday object kinds. Multi-word kinds ("teddy bear") are one label.
const std::vector<std::string>& object_kinds();
// 10 colours an object (or a furniture finish) can have.
const std::vector<std::string>& colours();
// Intrinsic size classes of an object of a kind: "small" or "big".
const std::vector<std::string>& sizes();
// 6 furniture kinds: shelf, wagon, table, desk, cabinet, sofa.
const std::vector<std::string>& furniture_kinds();
// Furniture finishes: wooden, metal, white, black, gray, ...
const std::vector<std::string>& finishes();
// The colours an object of `kind` is made in (a subset of colours()).
const std::vector<std::string>& colours_of(std::string_view kind);
// Category nouns a reader accepts for a kind: "fruit" (apple, banana, lemon) and
// "toy" (teddy bear, toy car, ball, rubber duck); empty when the kind has none.
std::string category_of(std::string_view kind);
// The category nouns, "fruit" and "toy", and whether `word` is one.
const std::vector<std::string>& categories();
bool is_category(std::string_view word);

// The misspellings the simulated labelers make, by the word they misspell ("green" ->
// "grean", "gren"): the instruction writer draws from them, the referential check reads them.
const std::map<std::string, std::vector<std::string>>& labeler_typos();

// Index of `label` in `list`, or -1.
int index_of(const std::vector<std::string>& list, std::string_view label);

}  // namespace aben::sim
