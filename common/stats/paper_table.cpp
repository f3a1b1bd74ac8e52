#include "aben/stats/paper_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "aben/stats/stats.hpp"
#include "aben/util/atomic_file.hpp"

namespace aben::stats {

namespace fs = std::filesystem;

const std::array<PaperNumbers, 5>& paper_numbers() {
  // The paper's Table IV (Section V-C): BLEU-1..4, ROUGE-L, METEOR, CIDEr, x 100.
  static const std::array<PaperNumbers, 5> numbers{{
      {"VSE", {43.9, 29.7, 19.0, 11.5, 35.7, 14.3, 21.3}, {1.5, 1.3, 1.7, 1.8, 1.2, 0.7, 4.2}},
      {"Multi-ABN", {49.1, 35.4, 24.0, 16.0, 37.8, 19.9, 27.5}, {0.9, 1.8, 2.3, 2.4, 1.4, 1.1, 5.0}},
      {"ABEN w/o BBSE", {58.2, 38.5, 23.7, 13.9, 42.8, 17.9, 38.0}, {1.4, 1.7, 2.6, 2.1, 1.2, 0.6, 2.7}},
      {"ABEN (SS)", {61.8, 46.6, 34.0, 24.7, 47.7, 22.0, 54.5}, {2.8, 3.3, 3.1, 2.9, 1.4, 1.5, 6.8}},
      {"ABEN (TF)", {60.2, 45.1, 33.5, 24.9, 48.2, 22.8, 57.6}, {1.9, 1.8, 2.2, 2.4, 1.3, 1.7, 4.6}},
  }};
  return numbers;
}

namespace {

nlohmann::json read_json_file(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path.string() + ": not JSON (" + e.what() + ")");
  }
}

// Calls line(json, "file:line") for every non-blank line of a JSON Lines file; returns their
// count. Throws std::runtime_error naming file:line when a line is not JSON.
template <typename Line>
std::size_t for_each_json_line(const fs::path& path, Line&& line) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  std::string text;
  std::size_t n = 0, line_no = 0;
  while (std::getline(in, text)) {
    ++line_no;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = path.string() + ":" + std::to_string(line_no);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(where + ": not JSON (" + e.what() + ")");
    }
    line(j, where);
    ++n;
  }
  return n;
}

double number_at(const nlohmann::json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_number())
    throw std::runtime_error(where + ": no number \"" + key + "\"");
  return j.at(key).get<double>();
}

// "seed<k>" -> k, else 0.
int seed_of(const std::string& folder) {
  if (folder.size() <= 4 || folder.compare(0, 4, "seed") != 0) return 0;
  int k = 0;
  for (std::size_t i = 4; i < folder.size(); ++i) {
    if (folder[i] < '0' || folder[i] > '9' || k > 100000) return 0;
    k = 10 * k + (folder[i] - '0');
  }
  return k;
}

std::vector<double> metric_values(const std::vector<RunScores>& runs, const std::string& metric) {
  std::vector<double> v;
  for (const auto& r : runs) v.push_back(r.scores.at(metric));
  return v;
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string format_p(double p) {
  if (p < 0.001) return "<0.001";
  return fixed(p, 3);
}

}  // namespace

RunScores run_scores_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw std::runtime_error(where + ": expected a JSON object");
  if (j.contains("split") && j.at("split") != "test")
    throw std::runtime_error(where + ": scores of split " + j.at("split").dump() + ", expected \"test\"");
  RunScores r;
  for (const auto metric : kTableMetrics) {
    const std::string key(metric);
    if (key == "Referential") {
      if (!j.contains("referential")) throw std::runtime_error(where + ": no \"referential\"");
      r.scores[key] = number_at(j.at("referential"), "share", where + " (referential)");
    } else {
      r.scores[key] = number_at(j, key, where);
    }
  }
  if (!j.contains("meteor_variant") || !j.at("meteor_variant").is_string())
    throw std::runtime_error(where + ": no string \"meteor_variant\"");
  r.meteor = j.at("meteor_variant").get<std::string>();
  return r;
}

std::string most_frequent_sentence(const std::vector<std::string>& sentences) {
  if (sentences.empty()) throw std::invalid_argument("most_frequent_sentence: no sentences");
  std::map<std::string, std::size_t> count;  // ordered: the first of a tie is the one that sorts first
  for (const auto& s : sentences) ++count[s];
  auto best = count.begin();
  for (auto it = count.begin(); it != count.end(); ++it)
    if (it->second > best->second) best = it;
  return best->first;
}

std::size_t write_constant_predictions(const fs::path& references, const std::string& sentence,
                                       const fs::path& predictions) {
  std::string out;
  const std::size_t n =
      for_each_json_line(references, [&](const nlohmann::json& j, const std::string& where) {
        if (!j.is_object() || !j.contains("id") || !j.at("id").is_string())
          throw std::runtime_error(where + ": no string \"id\"");
        out += nlohmann::ordered_json{{"id", j.at("id")}, {"candidate", sentence}}.dump() + "\n";
      });
  if (n == 0) throw std::runtime_error(references.string() + ": no references");
  util::write_file_atomically(predictions, out);
  return n;
}

std::map<std::string, double> eval_report_scores(const nlohmann::json& report, const std::string& where) {
  if (!report.is_object()) throw std::runtime_error(where + ": expected aben-eval's JSON report");
  std::map<std::string, double> scores;
  for (const auto metric : kTableMetrics) {
    const std::string key(metric);
    scores[key] = number_at(report, key == "Referential" ? "Referential_success" : key, where);
  }
  return scores;
}

std::vector<RunScores> read_row_runs(const fs::path& row_dir) {
  std::vector<RunScores> runs;
  std::error_code ec;
  if (!fs::is_directory(row_dir, ec)) return runs;
  for (const auto& entry : fs::directory_iterator(row_dir)) {
    const int seed = seed_of(entry.path().filename().string());
    const fs::path scores = entry.path() / "scores.json";
    if (seed == 0 || !fs::is_regular_file(scores, ec)) continue;
    RunScores r = run_scores_from_json(read_json_file(scores), scores.string());
    r.seed = seed;
    runs.push_back(std::move(r));
  }
  std::sort(runs.begin(), runs.end(), [](const RunScores& a, const RunScores& b) { return a.seed < b.seed; });
  return runs;
}

nlohmann::ordered_json build_paper_table(const PaperTableOptions& o) {
  std::map<std::string, std::vector<RunScores>> runs_of;
  std::string meteor;
  for (const auto& row : kPaperRows) {
    auto runs = read_row_runs(o.results / std::string(row.folder));
    for (const auto& r : runs) {
      if (meteor.empty()) meteor = r.meteor;
      if (r.meteor != meteor)
        throw std::runtime_error(std::string(row.folder) + "/seed" + std::to_string(r.seed) +
                                 ": METEOR setting \"" + r.meteor + "\", other runs have \"" + meteor + "\"");
    }
    runs_of[std::string(row.name)] = std::move(runs);
  }
  const auto& reference = runs_of.at(std::string(kReferenceRow));

  nlohmann::ordered_json table = {
      {"data", o.data}, {"split", "test"}, {"meteor", meteor.empty() ? std::string("1.5") : meteor}};
  if (table.at("meteor") == "1.5")
    table["meteor_note"] =
        "aben's METEOR 1.5 reimplementation (exact, stem, WordNet synonym modules), without the paraphrase "
        "module (docs/architecture.md, Deviations: Metrics)";
  table["t_test"] = "Welch, two-sided (unequal variances), Boost.Math students_t";
  table["std"] = "sample (n - 1)";
  if (!o.trivial.empty()) {
    const fs::path predictions = o.trivial / "predictions.jsonl", scores = o.trivial / "scores.json";
    std::ifstream in(predictions);
    std::string first;
    if (!std::getline(in, first)) throw std::runtime_error(predictions.string() + ": missing or empty");
    const auto scored = eval_report_scores(read_json_file(scores), scores.string());
    nlohmann::ordered_json ordered = nlohmann::ordered_json::object();
    for (const auto metric : kTableMetrics) ordered[std::string(metric)] = scored.at(std::string(metric));
    table["trivial"] = {
        {"name", "Most frequent training sentence"},
        {"candidate", nlohmann::json::parse(first).at("candidate")},
        {"predictions", o.predictions_prefix + "/" + o.trivial.filename().string() + "/predictions.jsonl"},
        {"scores", ordered}};
  }
  table["rows"] = nlohmann::ordered_json::array();
  for (const auto& row : kPaperRows) {
    const auto& runs = runs_of.at(std::string(row.name));
    nlohmann::ordered_json jr = {{"name", row.name}, {"runs", nlohmann::ordered_json::array()}};
    for (const auto& r : runs) {
      nlohmann::ordered_json scores = nlohmann::ordered_json::object();
      for (const auto metric : kTableMetrics) scores[std::string(metric)] = r.scores.at(std::string(metric));
      jr["runs"].push_back({{"seed", r.seed},
                            {"predictions", o.predictions_prefix + "/" + std::string(row.folder) + "/seed" +
                                                std::to_string(r.seed) + "/predictions.jsonl"},
                            {"scores", scores}});
    }
    if (runs.empty()) jr["note"] = "no finished runs";
    const bool tested = row.name != kReferenceRow && runs.size() >= 2 && reference.size() >= 2;
    for (const auto metric : kTableMetrics) {
      const std::string m(metric);
      const auto values = metric_values(runs, m);
      if (!values.empty()) jr["mean"][m] = mean(values);
      if (values.size() >= 2) jr["std"][m] = sample_std(values);
      if (tested) jr["p_vs_aben_tf"][m] = welch_t_test(values, metric_values(reference, m)).p;
    }
    table["rows"].push_back(std::move(jr));
  }
  return table;
}

std::string paper_table_markdown(const nlohmann::ordered_json& table) {
  static const char* kHeads[] = {"BLEU-1",  "BLEU-2", "BLEU-3", "BLEU-4",
                                 "ROUGE-L", "METEOR", "CIDEr",  "Referential"};
  std::ostringstream md;
  md << "# The paper's table, reproduced\n\n"
     << "Made by `bash launch_scripts/paper_table.sh` (the `table` preset; docs/architecture.md, "
        "\"Deviations from the paper\"). Test split of "
     << table.at("data").get<std::string>() << ", mean ± sample std over the runs (n), x 100; METEOR in its "
     << table.at("meteor").get<std::string>()
     << " setting. In each cell: ours / the paper's Table IV. Referential is the share of instructions the "
        "simulator's referential check accepts (no paper reports it). \"pending\": no finished run.\n\n";
  md << "| Method | n |";
  for (const char* h : kHeads) md << " " << h << " |";
  md << "\n|---|---|";
  for (std::size_t i = 0; i < std::size(kHeads); ++i) md << "---|";
  md << "\n";
  for (const auto& row : table.at("rows")) {
    const std::string name = row.at("name");
    const PaperNumbers* paper = nullptr;
    for (const auto& p : paper_numbers())
      if (p.row == name) paper = &p;
    md << "| " << name << " | " << row.at("runs").size() << " |";
    for (std::size_t i = 0; i < kTableMetrics.size(); ++i) {
      const std::string m(kTableMetrics[i]);
      constexpr double scale = 100.0;  // CIDEr too, as the paper prints it
      std::string ours = "pending";
      if (row.contains("mean")) {
        ours = fixed(scale * row.at("mean").at(m).get<double>(), 1);
        if (row.contains("std")) ours += "±" + fixed(scale * row.at("std").at(m).get<double>(), 1);
      }
      std::string theirs = "–";
      if (paper && i < 7) theirs = fixed(paper->mean[i], 1) + "±" + fixed(paper->std[i], 1);
      md << " " << ours << " / " << theirs << " |";
    }
    md << "\n";
  }
  if (table.contains("trivial")) {
    const auto& trivial = table.at("trivial");
    md << "| " << trivial.at("name").get<std::string>() << " (\""
       << trivial.at("candidate").get<std::string>() << "\") | – |";
    for (const auto metric : kTableMetrics)
      md << " " << fixed(100.0 * trivial.at("scores").at(std::string(metric)).get<double>(), 1) << " |";
    md << "\n";
  }
  md << "\nWelch's two-sided t-test against ABEN (TF), p-values:\n\n| Method |";
  for (const char* h : kHeads) md << " " << h << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < std::size(kHeads); ++i) md << "---|";
  md << "\n";
  for (const auto& row : table.at("rows")) {
    if (row.at("name") == kReferenceRow) continue;
    md << "| " << row.at("name").get<std::string>() << " |";
    for (const auto metric : kTableMetrics) {
      const std::string m(metric);
      md << " " << (row.contains("p_vs_aben_tf") ? format_p(row.at("p_vs_aben_tf").at(m).get<double>()) : "–")
         << " |";
    }
    md << "\n";
  }
  return md.str();
}

std::size_t write_compact_predictions(const fs::path& full, const fs::path& predictions,
                                      const fs::path& references) {
  std::string preds, refs;
  const std::size_t n = for_each_json_line(full, [&](const nlohmann::json& j, const std::string& where) {
    if (!j.is_object() || !j.contains("id") || !j.contains("candidate") || !j.at("candidate").is_string())
      throw std::runtime_error(where + ": expected an object with \"id\" and \"candidate\"");
    preds += nlohmann::ordered_json{{"id", j.at("id")}, {"candidate", j.at("candidate")}}.dump() + "\n";
    if (!references.empty()) {
      if (!j.contains("references") || !j.at("references").is_array())
        throw std::runtime_error(where + ": no \"references\" array");
      refs += nlohmann::ordered_json{{"id", j.at("id")}, {"references", j.at("references")}}.dump() + "\n";
    }
  });
  if (n == 0) throw std::runtime_error(full.string() + ": no predictions");
  util::write_file_atomically(predictions, preds);
  if (!references.empty()) util::write_file_atomically(references, refs);
  return n;
}

}  // namespace aben::stats
