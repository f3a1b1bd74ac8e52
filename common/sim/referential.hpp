#pragma once
// The referential check: does a fetching instruction pick out its target, and nothing
// else, in a scene? It parses the closed vocabulary of the simulator (object kinds,
// category nouns, colours, sizes, relations, levels, furniture kinds, finishes, sides),
// tolerates the misspellings a human reader would (known typos, one-edit slips on words
// of 4+ letters), and evaluates the parsed expression on the scene graph.
// It scores generated instructions as well as the simulator's own references.
#include <string>
#include <string_view>
#include <vector>

#include "aben/sim/referring.hpp"
#include "aben/sim/scene_graph.hpp"

namespace aben::sim {

struct ParseResult {
  bool ok = false;  // a target object phrase was found
  Description description;
  std::string error;                       // why parsing failed ("no object kind named", ...)
  std::vector<std::string> unknown_words;  // content words outside the vocabulary
};

// What a sentence does in its scene; every outcome but kUnique fails the check.
enum class Outcome { kUnique, kAmbiguous, kPicksOutNothing, kNamesAnotherObject, kUnparsed };
const char* outcome_name(Outcome o);  // "unique", "ambiguous", "picks_out_nothing", ...

struct ReferentialResult {
  bool passes = false;  // the sentence picks out the target and only it
  Outcome outcome = Outcome::kUnparsed;
  std::vector<int> candidates;  // ids of the objects the sentence picks out
  std::string reason;           // "unique", "ambiguous: 3 candidates", "names object 4, not the target", ...
  Description parsed;
};

// Lowercases, splits on spaces and punctuation (keeps "left-hand"), maps misspellings and
// synonyms to canonical words.
std::vector<std::string> normalise_words(std::string_view sentence);
ParseResult parse_instruction(std::string_view sentence);
// Throws std::out_of_range if target_id is not an object of the scene.
ReferentialResult check_reference(const SceneGraph& graph, int target_id, std::string_view sentence);

}  // namespace aben::sim
