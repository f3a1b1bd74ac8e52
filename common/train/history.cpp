#include "aben/train/history.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "aben/util/atomic_file.hpp"

namespace aben::train {

namespace {

// Column name -> accessor, in CSV order. One table drives the header, writing and reading.
struct Column {
  const char* name;
  double (*get)(const EpochRecord&);
  void (*set)(EpochRecord&, double);
};

#define ABEN_COLUMN(field)                                                   \
  Column {                                                                   \
#field, [](const EpochRecord& r) { return static_cast<double>(r.field); }, \
           [](EpochRecord& r, double v) { r.field = static_cast<decltype(r.field)>(v); } \
  }

const std::vector<Column>& columns() {
  static const std::vector<Column> kColumns = {
      ABEN_COLUMN(epoch),
      ABEN_COLUMN(step),
      ABEN_COLUMN(train_visual),
      ABEN_COLUMN(train_linguistic),
      ABEN_COLUMN(train_generation),
      Column{"train_total", [](const EpochRecord& r) { return r.train_total(); },
             [](EpochRecord&, double) {}},
      ABEN_COLUMN(val_visual),
      ABEN_COLUMN(val_linguistic),
      ABEN_COLUMN(val_generation),
      Column{"val_total", [](const EpochRecord& r) { return r.val_total(); }, [](EpochRecord&, double) {}},
      ABEN_COLUMN(val_meteor),
      ABEN_COLUMN(val_bleu4),
      ABEN_COLUMN(val_cider),
      ABEN_COLUMN(val_referential),
      ABEN_COLUMN(teacher_forcing),
      ABEN_COLUMN(seconds),
      ABEN_COLUMN(train_reward),
  };
  return kColumns;
}
#undef ABEN_COLUMN

}  // namespace

int best_epoch(const std::vector<EpochRecord>& records, const std::string& select,
               const SelectionFloors& floors) {
  if (select != "meteor" && select != "referential")
    throw std::invalid_argument("selection rule \"" + select + "\": expected \"meteor\" or \"referential\"");
  const bool any_clears =
      std::any_of(records.begin(), records.end(), [&](const EpochRecord& r) { return floors.cleared_by(r); });
  const EpochRecord* best = nullptr;
  for (const auto& r : records) {
    if (any_clears && !floors.cleared_by(r)) continue;
    const bool better = !best || (select == "referential" ? r.val_referential > best->val_referential ||
                                                                (r.val_referential == best->val_referential &&
                                                                 r.val_meteor > best->val_meteor)
                                                          : r.val_meteor > best->val_meteor);
    if (better) best = &r;
  }
  return best ? best->epoch : 0;
}

int first_self_critical_epoch(const std::vector<EpochRecord>& records) {
  for (const auto& r : records)
    if (r.train_reward > 0) return r.epoch;
  return 0;
}

const std::vector<std::string>& csv_columns() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> n;
    for (const auto& c : columns()) n.emplace_back(c.name);
    return n;
  }();
  return kNames;
}

nlohmann::json to_json(const EpochRecord& r) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& c : columns()) j[c.name] = c.get(r);
  j["epoch"] = r.epoch;
  j["step"] = r.step;
  return j;
}

EpochRecord epoch_record_from_json(const nlohmann::json& j) {
  EpochRecord r;
  for (const auto& c : columns()) {
    const std::string name = c.name;
    if (name == "train_total" || name == "val_total") continue;
    if ((name == "val_referential" || name == "train_reward") && !j.contains(name))
      continue;  // optional (older files)
    if (!j.contains(name) || !j.at(name).is_number())
      throw std::invalid_argument("epoch record: missing or non-numeric key \"" + name + "\"");
    c.set(r, j.at(name).get<double>());
  }
  return r;
}

void write_csv(const std::filesystem::path& path, const std::vector<EpochRecord>& records) {
  std::ostringstream out;
  const auto& cols = columns();
  for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i].name;
  out << '\n';
  for (const auto& r : records) {
    for (std::size_t i = 0; i < cols.size(); ++i) {
      const std::string name = cols[i].name;
      if (i) out << ',';
      if (name == "epoch" || name == "step")
        out << static_cast<long long>(cols[i].get(r));
      else
        out << std::setprecision(9) << cols[i].get(r);
    }
    out << '\n';
  }
  util::write_file_atomically(path, out.str(), util::ParentFolder::kCreate);
}

std::vector<EpochRecord> read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("training log " + path.string() + ": cannot be read");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("training log " + path.string() + ": empty file");
  std::string expected;
  for (const auto& n : csv_columns()) expected += (expected.empty() ? "" : ",") + n;
  if (line != expected)
    throw std::runtime_error("training log " + path.string() + ": line 1: header is \"" + line +
                             "\", expected \"" + expected + "\"");
  std::vector<EpochRecord> records;
  int line_no = 1;
  const auto& cols = columns();
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) fields.push_back(f);
    if (fields.size() != cols.size())
      throw std::runtime_error("training log " + path.string() + ": line " + std::to_string(line_no) + ": " +
                               std::to_string(fields.size()) + " columns, expected " +
                               std::to_string(cols.size()));
    EpochRecord r;
    for (std::size_t i = 0; i < cols.size(); ++i) {
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(fields[i], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != fields[i].size())
        throw std::runtime_error("training log " + path.string() + ": line " + std::to_string(line_no) +
                                 ": column " + cols[i].name + " is not a number: \"" + fields[i] + "\"");
      cols[i].set(r, v);
    }
    records.push_back(r);
  }
  return records;
}

}  // namespace aben::train
