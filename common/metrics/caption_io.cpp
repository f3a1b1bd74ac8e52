#include "aben/metrics/caption_io.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

namespace aben::metrics {
namespace {

using nlohmann::json;

using Record = JsonRecord;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaptionInputError(path + ": cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// 1-based line and column of a byte offset (nlohmann reports the byte after the error).
std::pair<std::size_t, std::size_t> line_col(const std::string& text, std::size_t byte) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {line, col};
}

std::string short_reason(const json::parse_error& e) {
  // "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error ..." -> after ": "
  std::string what = e.what();
  const auto pos = what.find("syntax error");
  return pos == std::string::npos ? what : what.substr(pos);
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::vector<Record> read_jsonl(const std::string& path, const std::string& text) {
  std::vector<Record> out;
  std::size_t start = 0, line_no = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    ++line_no;
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    if (line.find_first_not_of(" \t\r") == std::string::npos) {
      if (end == text.size()) break;
      continue;
    }
    const std::string where = path + ":" + std::to_string(line_no);
    try {
      out.push_back({json::parse(line), where});
    } catch (const json::parse_error& e) {
      throw CaptionInputError(where + ": malformed JSON at column " + std::to_string(e.byte) + ": " +
                              short_reason(e));
    } catch (const json::out_of_range& e) {  // a number beyond double, like 1e999
      throw CaptionInputError(where + ": malformed JSON: " + e.what());
    }
    if (!out.back().value.is_object())
      throw CaptionInputError(where + ": expected a JSON object, got " +
                              std::string(out.back().value.type_name()));
    if (end == text.size()) break;
  }
  if (out.empty()) throw CaptionInputError(path + ": no items (the file is empty)");
  return out;
}

std::vector<Record> read_records(const std::string& path) {
  const std::string text = read_text(path);
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw CaptionInputError(path + ": no items (the file is empty)");
  if (ends_with(path, ".jsonl")) return read_jsonl(path, text);
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::out_of_range& e) {  // a number beyond double, like 1e999
    throw CaptionInputError(path + ": malformed JSON: " + e.what());
  } catch (const json::parse_error& e) {
    // More than one object, one per line: JSON Lines.
    const auto first_nl = text.find('\n', text.find_first_not_of(" \t\r\n"));
    if (first_nl != std::string::npos) {
      const std::string first_line = text.substr(0, first_nl);
      bool first_is_object = false;
      try {
        first_is_object = json::parse(first_line).is_object();
      } catch (const json::exception&) {  // parse_error or out_of_range: not a JSON Lines file
      }
      if (first_is_object) return read_jsonl(path, text);
    }
    const auto [line, col] = line_col(text, e.byte);
    throw CaptionInputError(path + ":" + std::to_string(line) + ":" + std::to_string(col) +
                            ": malformed JSON: " + short_reason(e));
  }
  json* array = nullptr;
  if (doc.is_array()) {
    array = &doc;
  } else if (doc.is_object()) {
    if (doc.contains("id")) return {{doc, path + ":1"}};  // JSON Lines with one line
    for (const char* key : {"items", "predictions", "references"}) {
      auto it = doc.find(key);
      if (it != doc.end() && it->is_array()) {
        array = &*it;
        break;
      }
    }
  }
  if (!array)
    throw CaptionInputError(
        path + ": expected a JSON array of items, an object with an \"items\" array, or JSON Lines");
  std::vector<Record> out;
  out.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    const std::string where = path + ": item " + std::to_string(i);
    if (!(*array)[i].is_object())
      throw CaptionInputError(where + ": expected a JSON object, got " +
                              std::string((*array)[i].type_name()));
    out.push_back({std::move((*array)[i]), where});  // moved, not copied: doc is ours
  }
  if (out.empty()) throw CaptionInputError(path + ": no items (the array is empty)");
  return out;
}

std::string get_id(const Record& r) {
  auto it = r.value.find("id");
  if (it == r.value.end()) throw CaptionInputError(r.where + ": missing field \"id\"");
  if (it->is_string()) {
    if (it->get<std::string>().empty()) throw CaptionInputError(r.where + ": field \"id\" is empty");
    return it->get<std::string>();
  }
  if (it->is_number_integer()) return std::to_string(it->get<long long>());
  throw CaptionInputError(r.where + ": field \"id\" must be a string or an integer, got " +
                          std::string(it->type_name()));
}

std::string label(const Record& r, const std::string& id) { return r.where + " (id \"" + id + "\")"; }

std::string get_candidate(const Record& r, const std::string& id) {
  for (const char* key : {"candidate", "text", "caption"}) {
    auto it = r.value.find(key);
    if (it == r.value.end()) continue;
    if (!it->is_string())
      throw CaptionInputError(label(r, id) + ": field \"" + key + "\" must be a string, got " +
                              std::string(it->type_name()));
    return it->get<std::string>();
  }
  throw CaptionInputError(label(r, id) + ": missing field \"candidate\" (or \"text\")");
}

std::vector<std::string> get_references(const Record& r, const std::string& id) {
  auto it = r.value.find("references");
  if (it == r.value.end()) throw CaptionInputError(label(r, id) + ": missing field \"references\"");
  if (!it->is_array())
    throw CaptionInputError(label(r, id) + ": field \"references\" must be a list of strings, got " +
                            std::string(it->type_name()));
  if (it->empty())
    throw CaptionInputError(label(r, id) + ": field \"references\" is empty (an item needs at least one)");
  std::vector<std::string> refs;
  for (std::size_t k = 0; k < it->size(); ++k) {
    if (!(*it)[k].is_string())
      throw CaptionInputError(label(r, id) + ": references[" + std::to_string(k) +
                              "] must be a string, got " + std::string((*it)[k].type_name()));
    refs.push_back((*it)[k].get<std::string>());
  }
  return refs;
}

template <typename T>
void check_unique(const std::vector<T>& items, const std::string& path) {
  std::unordered_map<std::string, const std::string*> seen;
  for (const auto& it : items) {
    auto [pos, inserted] = seen.emplace(it.id, &it.where);
    if (!inserted)
      throw CaptionInputError(it.where + ": duplicate id \"" + it.id + "\" (first at " + *pos->second +
                              ") in " + path);
  }
}

}  // namespace

std::vector<JsonRecord> read_json_records(const std::string& path) { return read_records(path); }
std::string json_record_id(const JsonRecord& record) { return get_id(record); }

std::vector<Prediction> read_predictions(const std::string& path) {
  std::vector<Prediction> out;
  for (const auto& r : read_records(path)) {
    std::string id = get_id(r);
    std::string cand = get_candidate(r, id);
    out.push_back({std::move(id), std::move(cand), r.where});
  }
  check_unique(out, path);
  return out;
}

std::vector<ReferenceSet> read_references(const std::string& path) {
  std::vector<ReferenceSet> out;
  for (const auto& r : read_records(path)) {
    std::string id = get_id(r);
    auto refs = get_references(r, id);
    out.push_back({std::move(id), std::move(refs), r.where});
  }
  check_unique(out, path);
  return out;
}

std::vector<CaptionItem> read_golden(const std::string& path) {
  std::vector<CaptionItem> out;
  std::vector<Prediction> ids;  // for the duplicate check
  for (const auto& r : read_records(path)) {
    CaptionItem item;
    item.id = get_id(r);
    item.candidate = get_candidate(r, item.id);
    item.references = get_references(r, item.id);
    ids.push_back({item.id, {}, r.where});
    out.push_back(std::move(item));
  }
  check_unique(ids, path);
  return out;
}

std::vector<CaptionItem> join_predictions(const std::vector<Prediction>& predictions,
                                          const std::vector<ReferenceSet>& references,
                                          const std::string& references_path,
                                          std::vector<std::string>* unused_reference_ids) {
  std::unordered_map<std::string, const ReferenceSet*> by_id;
  for (const auto& r : references) by_id.emplace(r.id, &r);
  std::vector<CaptionItem> items;
  items.reserve(predictions.size());
  std::unordered_set<std::string> used;
  for (const auto& p : predictions) {
    auto it = by_id.find(p.id);
    if (it == by_id.end())
      throw CaptionInputError(p.where + ": id \"" + p.id + "\" has no references in " + references_path);
    if (it->second->references.empty())
      throw CaptionInputError(it->second->where + ": id \"" + p.id + "\" has an empty \"references\" list");
    items.push_back({p.id, p.candidate, it->second->references});
    used.insert(p.id);
  }
  if (unused_reference_ids) {
    unused_reference_ids->clear();
    for (const auto& r : references)
      if (!used.count(r.id)) unused_reference_ids->push_back(r.id);
  }
  return items;
}

}  // namespace aben::metrics
