#include "aben/metrics/report.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>

#include "aben/metrics/meteor.hpp"
#include "aben/metrics/tokenizer.hpp"

namespace aben::metrics {
namespace {

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

ReportFormat parse_report_format(std::string_view name) {
  if (name == "text") return ReportFormat::kText;
  if (name == "json") return ReportFormat::kJson;
  if (name == "csv") return ReportFormat::kCsv;
  throw std::invalid_argument("unknown format '" + std::string(name) + "' (expected text, json or csv)");
}

void write_corpus_report(std::ostream& out, const CorpusScores& s, ReportFormat format) {
  const bool has_meteor = !s.meteor_variant.empty();
  switch (format) {
    case ReportFormat::kJson: {
      nlohmann::ordered_json j;
      for (auto name : kMetricNames) {
        if (name == "METEOR" && !has_meteor) continue;
        j[std::string(name)] = s.get(name);
      }
      if (s.referential_success) {
        j[std::string(kReferentialName)] = *s.referential_success;
        if (s.referential_scored) j[std::string(kReferentialItemsName)] = s.referential_scored;
      }
      out << j.dump(1) << "\n";
      break;
    }
    case ReportFormat::kCsv:
      out << "metric,score\n";
      for (auto name : kMetricNames) {
        if (name == "METEOR" && !has_meteor) continue;
        out << name << "," << number(s.get(name)) << "\n";
      }
      if (s.referential_success) {
        out << kReferentialName << "," << number(*s.referential_success) << "\n";
        if (s.referential_scored) out << kReferentialItemsName << "," << s.referential_scored << "\n";
      }
      break;
    case ReportFormat::kText: {
      out << s.n_items << " items, tokenizer " << kTokenizerName;
      if (has_meteor) out << ", METEOR setting \"" << s.meteor_variant << "\"";
      out << "\n";
      char line[160];
      std::snprintf(line, sizeof line, "%-11s %10s\n", "metric", "score");
      out << line;
      for (auto name : kMetricNames) {
        if (name == "METEOR" && !has_meteor) continue;
        std::snprintf(line, sizeof line, "%-11s %10.6f\n", std::string(name).c_str(), s.get(name));
        out << line;
      }
      if (s.referential_success) {
        std::snprintf(line, sizeof line, "%-11s %10.6f", "Referential", *s.referential_success);
        out << line;
        if (s.referential_scored) {
          out << "  (" << s.referential_passed << " of " << s.referential_scored
              << " items with a scene pass";
          if (s.referential_scored < s.n_items)
            out << "; " << s.n_items - s.referential_scored << " without a scene not scored";
          out << ")";
        }
        out << "\n";
      }
      if (has_meteor && s.meteor_variant == "1.5") out << "note: " << kParaphraseNote << "\n";
      break;
    }
  }
}

void write_per_item(std::ostream& out, const CorpusScores& s, bool csv) {
  const bool has_meteor = !s.meteor_variant.empty();
  bool has_referential = false;
  for (const auto& item : s.items) has_referential = has_referential || item.referential_success.has_value();
  if (csv) {
    out << "id";
    for (auto name : kMetricNames)
      if (name != "METEOR" || has_meteor) out << "," << name;
    if (has_referential) out << "," << kReferentialName << ",referential_reason";
    out << "\n";
  }
  for (const auto& item : s.items) {
    if (csv) {
      out << csv_field(item.id);
      for (auto name : kMetricNames)
        if (name != "METEOR" || has_meteor) out << "," << number(item.get(name));
      if (has_referential)
        out << "," << (item.referential_success ? number(*item.referential_success) : "") << ","
            << (item.referential_success ? csv_field(item.referential_reason) : "");
      out << "\n";
    } else {
      nlohmann::ordered_json j;
      j["id"] = item.id;
      for (auto name : kMetricNames)
        if (name != "METEOR" || has_meteor) j[std::string(name)] = item.get(name);
      if (item.referential_success) {
        j[std::string(kReferentialName)] = *item.referential_success;
        j["referential_reason"] = item.referential_reason;
      }
      out << j.dump() << "\n";
    }
  }
}

}  // namespace aben::metrics
