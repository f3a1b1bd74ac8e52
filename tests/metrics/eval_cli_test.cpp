// aben-eval run as a real process: golden output, file formats, and its error messages.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "aben/data/dataset.hpp"
#include "aben/data/simulated_dataset.hpp"
#include "hand_scene.hpp"
#include "support/scratch_dir.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kEval = ABEN_BIN_DIR "/aben-eval";
const std::string kCases = ABEN_SHARED_DIR "/metrics-golden/cases_public.json";
const std::string kExpected = ABEN_SHARED_DIR "/metrics-golden/cases_public.expected.json";

struct CliResult {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class EvalCli : public ::testing::Test {
 protected:
  fs::path write(const std::string& name, const std::string& text) { return dir_.write(name, text); }

  CliResult run(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = kEval + " " + args + " > " + out.string() + " 2> " + err.string();
    const int status = std::system(cmd.c_str());
    CliResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }

  // aben-eval's stderr on predictions `p` against references `r`, which it must refuse.
  std::string failure_of(const fs::path& p, const fs::path& r) {
    const CliResult x = run("-p " + p.string() + " -r " + r.string());
    EXPECT_NE(x.code, 0) << "aben-eval accepted " << p << " against " << r;
    return x.err;
  }

  aben::test::ScratchDir dir_{"aben_eval_cli"};
};

json golden_items() {
  std::ifstream in(kCases);
  return json::parse(in)["items"];
}

TEST_F(EvalCli, GoldenJsonMatchesTheReferenceImplementations) {
  const CliResult r = run("--golden " + kCases + " --format json --meteor nltk");
  ASSERT_EQ(r.code, 0) << r.err;
  const json got = json::parse(r.out);
  std::ifstream in(kExpected);
  const json expected = json::parse(in)["corpus"];
  for (const char* name : {"Bleu_1", "Bleu_2", "Bleu_3", "Bleu_4", "ROUGE_L", "CIDEr"})
    EXPECT_NEAR(got.at(name).get<double>(), expected.at(name).get<double>(), 1e-9) << name;
  EXPECT_NEAR(got.at("METEOR").get<double>(), expected.at("METEOR").get<double>(), 0.01);
  EXPECT_EQ(got.size(), 7u);  // exactly pycocoevalcap's names
}

TEST_F(EvalCli, PredictionsAndReferencesInJsonAndJsonLinesGiveTheGoldenScores) {
  const json items = golden_items();
  json preds = json::array(), refs = json::array();
  std::string preds_l, refs_l;
  for (const auto& it : items) {
    preds.push_back({{"id", it["id"]}, {"text", it["candidate"]}});
    refs.push_back({{"id", it["id"]}, {"references", it["references"]}});
    preds_l += json{{"id", it["id"]}, {"candidate", it["candidate"]}}.dump() + "\n";
    refs_l += json{{"id", it["id"]}, {"references", it["references"]}}.dump() + "\n";
  }
  const auto pj = write("preds.json", preds.dump()), rj = write("refs.json", json{{"items", refs}}.dump());
  const auto pl = write("preds.jsonl", preds_l), rl = write("refs.jsonl", refs_l);
  const CliResult golden = run("--golden " + kCases + " --format json");
  const CliResult a = run("--predictions " + pj.string() + " --references " + rj.string() + " --format json");
  const CliResult b = run("-p " + pl.string() + " -r " + rl.string() + " --format json");
  ASSERT_EQ(golden.code, 0) << golden.err;
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(json::parse(a.out), json::parse(golden.out));
  EXPECT_EQ(json::parse(b.out), json::parse(golden.out));
}

TEST_F(EvalCli, TextAndCsvTables) {
  const CliResult t = run("--golden " + kCases);
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("200 items"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("CIDEr"), std::string::npos);
  EXPECT_NE(t.out.find("paraphrase"), std::string::npos);  // METEOR 1.5 says what it lacks
  const CliResult c = run("--golden " + kCases + " --format csv --meteor nltk");
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_EQ(c.out.rfind("metric,score\nBleu_1,", 0), 0u) << c.out;
  EXPECT_NE(c.out.find("\nMETEOR,0.678094"), std::string::npos) << c.out;
}

TEST_F(EvalCli, PerItemFileCsvAndJsonLines) {
  const fs::path csv = dir_ / "items.csv", jl = dir_ / "items.jsonl";
  ASSERT_EQ(run("--golden " + kCases + " --meteor nltk --per-item " + csv.string()).code, 0);
  ASSERT_EQ(run("--golden " + kCases + " --meteor nltk --per-item " + jl.string()).code, 0);
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "id,Bleu_1,Bleu_2,Bleu_3,Bleu_4,METEOR,ROUGE_L,CIDEr");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 200);
  std::ifstream jin(jl);
  std::getline(jin, line);
  const json first = json::parse(line);
  EXPECT_EQ(first.at("id"), "s1-000");
  EXPECT_NEAR(first.at("CIDEr").get<double>(), 0.972119158987898, 1e-9);
  EXPECT_NEAR(first.at("METEOR").get<double>(), 0.9084673899488714, 1e-9);
}

// Inputs aben-eval refuses, and what its message must name (the file, the line or item, the field).
struct RefusedInput {
  std::string name;
  std::string predictions_file, predictions, references_file, references;
  std::vector<std::string> named;
};
void PrintTo(const RefusedInput& in, std::ostream* os) { *os << in.name; }  // gtest names a failing case

const std::string kReferencesOfA = "{\"id\": \"a\", \"references\": [\"x\"]}\n";
const std::string kReferencesOfAB = kReferencesOfA + "{\"id\": \"b\", \"references\": [\"x\"]}\n";

const RefusedInput kRefusedInputs[] = {
    {"missing_id_in_references",
     "p.jsonl",
     "{\"id\": \"a\", \"candidate\": \"take the cup\"}\n{\"id\": \"b\", \"candidate\": \"x\"}\n",
     "r.jsonl",
     "{\"id\": \"a\", \"references\": [\"take the cup\"]}\n",
     {"p.jsonl:2", "\"b\" has no references in", "r.jsonl"}},
    {"item_without_references",
     "p.json",
     R"([{"id": "a", "candidate": "take the cup"}])",
     "r.json",
     R"([{"id": "a", "references": []}])",
     {"r.json: item 0 (id \"a\"): field \"references\" is empty"}},
    {"missing_candidate",
     "p.jsonl",
     "{\"id\": \"a\", \"candidate\": \"x\"}\n{\"id\": \"b\"}\n",
     "r.jsonl",
     kReferencesOfAB,
     {"p.jsonl:2 (id \"b\"): missing field \"candidate\""}},
    {"missing_id",
     "q.jsonl",
     "{\"candidate\": \"x\"}\n",
     "r.jsonl",
     kReferencesOfAB,
     {"q.jsonl:1: missing field \"id\""}},
    {"reference_not_a_string",
     "ok.jsonl",
     "{\"id\": \"a\", \"candidate\": \"x\"}\n",
     "s.jsonl",
     "{\"id\": \"a\", \"references\": [\"x\", 3]}\n",
     {"references[1] must be a string"}},
    {"malformed_json",
     "bad.json",
     "[\n  {\"id\": \"a\", \"candidate\": \"x\"},\n  {\"id\": \"b\" \"candidate\": \"y\"}\n]\n",
     "r.jsonl",
     kReferencesOfA,
     {"bad.json:3:", "malformed JSON"}},
    {"malformed_json_lines",
     "bad.jsonl",
     "{\"id\": \"a\", \"candidate\": \"x\"}\n{\"id\": \"b\", \n",
     "r.jsonl",
     kReferencesOfA,
     {"bad.jsonl:2: malformed JSON"}},
    {"duplicate_id",
     "p.jsonl",
     "{\"id\": \"a\", \"candidate\": \"x\"}\n{\"id\": \"a\", \"candidate\": \"y\"}\n",
     "r.jsonl",
     kReferencesOfA,
     {"duplicate id \"a\""}},
    {"empty_file", "empty.json", "  \n", "r.jsonl", kReferencesOfA, {"empty.json: no items"}},
};

class EvalCliRefuses : public EvalCli, public ::testing::WithParamInterface<RefusedInput> {};

TEST_P(EvalCliRefuses, NamingTheFileAndTheFault) {
  const RefusedInput& in = GetParam();
  const std::string err =
      failure_of(write(in.predictions_file, in.predictions), write(in.references_file, in.references));
  for (const auto& part : in.named) EXPECT_NE(err.find(part), std::string::npos) << part << "\n" << err;
}

INSTANTIATE_TEST_SUITE_P(BadInputs, EvalCliRefuses, ::testing::ValuesIn(kRefusedInputs),
                         [](const ::testing::TestParamInfo<RefusedInput>& input) {
                           return input.param.name;
                         });

TEST_F(EvalCli, GoldenItemWithoutReferencesIsNamed) {
  const auto g = write("g.json", R"({"items": [{"id": "q", "candidate": "take"}]})");
  const CliResult y = run("--golden " + g.string());
  EXPECT_NE(y.code, 0);
  EXPECT_NE(y.err.find("g.json: item 0 (id \"q\"): missing field \"references\""), std::string::npos)
      << y.err;
}

TEST_F(EvalCli, UsageErrors) {
  EXPECT_NE(run("").code, 0);
  EXPECT_NE(run("--golden " + kCases + " --format xml").code, 0);
  EXPECT_NE(run("--golden " + kCases + " --meteor 2.0").code, 0);
  EXPECT_NE(run("--golden /nonexistent.json").code, 0);
  const CliResult only_p = run("-p " + kCases);
  EXPECT_NE(only_p.code, 0);
}

// Four predictions, three with a scene: "the cup" of a scene with three cups fails, the
// cup named by its relation to the apple and the blue glass pass; the bear has no scene.
class EvalCliScenes : public EvalCli {
 protected:
  void SetUp() override {
    EvalCli::SetUp();
    preds_ =
        write("p.jsonl",
              "{\"id\": \"type-only\", \"candidate\": \"bring me the cup\"}\n"
              "{\"id\": \"relation\", \"candidate\": \"bring me the red cup to the left of the apple\"}\n"
              "{\"id\": \"no-scene\", \"candidate\": \"bring me the teddy bear\"}\n"
              "{\"id\": \"colour\", \"candidate\": \"take the blue glass\"}\n")
            .string();
    refs_ =
        write("r.jsonl",
              "{\"id\": \"type-only\", \"references\": [\"bring me the red cup to the left of the apple\"]}\n"
              "{\"id\": \"relation\", \"references\": [\"bring me the red cup left of the apple\"]}\n"
              "{\"id\": \"no-scene\", \"references\": [\"bring me the teddy bear\"]}\n"
              "{\"id\": \"colour\", \"references\": [\"take the glass on the wagon\"]}\n")
            .string();
    scene_ = aben::metrics::test::hand_scene();
    scenes_ = write("scenes.jsonl", line("type-only", 0) + line("relation", 0) + line("colour", 3)).string();
  }
  std::string line(const std::string& id, int target) const {
    return json{{"id", id}, {"target_id", target}, {"scene", scene_}}.dump() + "\n";
  }
  std::string base() const { return "-p " + preds_ + " -r " + refs_ + " --no-meteor "; }

  std::string preds_, refs_, scenes_;
  json scene_;
};

TEST_F(EvalCliScenes, ReferentialInJsonCsvTextAndPerItem) {
  const CliResult plain = run(base() + "--format json");
  const CliResult r =
      run(base() + "--scenes " + scenes_ + " --format json --per-item " + (dir_ / "items.jsonl").string());
  ASSERT_EQ(plain.code, 0) << plain.err;
  ASSERT_EQ(r.code, 0) << r.err;
  json got = json::parse(r.out);
  EXPECT_DOUBLE_EQ(got.at("Referential_success").get<double>(), 2.0 / 3.0);  // over the 3 items with a scene
  EXPECT_EQ(got.at("Referential_items").get<int>(), 3);
  got.erase("Referential_success");
  got.erase("Referential_items");
  EXPECT_EQ(got, json::parse(plain.out));  // the n-gram metrics are unchanged
  EXPECT_NE(r.err.find("1 of 4 item(s) have no scene"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\"no-scene\""), std::string::npos) << r.err;

  std::ifstream in(dir_ / "items.jsonl");
  std::string text;
  std::vector<json> rows;
  while (std::getline(in, text)) rows.push_back(json::parse(text));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].at("id"), "type-only");
  EXPECT_EQ(rows[0].at("Referential_success").get<double>(), 0.0);
  EXPECT_NE(rows[0].at("referential_reason").get<std::string>().find("ambiguous"), std::string::npos)
      << rows[0];
  EXPECT_EQ(rows[1].at("Referential_success").get<double>(), 1.0);
  EXPECT_FALSE(rows[2].contains("Referential_success"));
  EXPECT_EQ(rows[3].at("Referential_success").get<double>(), 1.0);

  const CliResult t = run(base() + "--scenes " + scenes_ + " -q");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(
      t.out.find("Referential   0.666667  (2 of 3 items with a scene pass; 1 without a scene not scored)"),
      std::string::npos)
      << t.out;
  EXPECT_TRUE(t.err.empty()) << t.err;  // --quiet
  const CliResult c =
      run(base() + "--scenes " + scenes_ + " --format csv -q --per-item " + (dir_ / "i.csv").string());
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("\nReferential_success,0.6666666666666"), std::string::npos) << c.out;
  std::ifstream cin(dir_ / "i.csv");
  std::getline(cin, text);
  EXPECT_EQ(text, "id,Bleu_1,Bleu_2,Bleu_3,Bleu_4,ROUGE_L,CIDEr,Referential_success,referential_reason");
  std::getline(cin, text);
  EXPECT_EQ(text.rfind("type-only,", 0), 0u);
  EXPECT_NE(text.find(",0,ambiguous"), std::string::npos) << text;
}

TEST_F(EvalCliScenes, BadScenesFilesAreNamed) {
  const auto missing =
      write("m.jsonl", line("type-only", 0) + json{{"id", "relation"}, {"scene", scene_}}.dump() + "\n");
  const CliResult a = run(base() + "--scenes " + missing.string());
  EXPECT_EQ(a.code, 1);
  EXPECT_NE(a.err.find("m.jsonl:2 (id \"relation\"): missing field \"target_id\""), std::string::npos)
      << a.err;
  const auto absent = write("t.jsonl", line("type-only", 0) + line("relation", 42));
  const CliResult b = run(base() + "--scenes " + absent.string());
  EXPECT_EQ(b.code, 1);
  EXPECT_NE(
      b.err.find("t.jsonl:2 (id \"relation\"): field \"target_id\": target_id 42 is not an object of scene"),
      std::string::npos)
      << b.err;
  json broken = scene_;
  broken["objects"][1]["box"] = {1, 2, 3};
  const auto bad_scene =
      write("b.json", json::array({{{"id", "colour"}, {"target_id", 3}, {"scene", broken}}}).dump());
  const CliResult c = run(base() + "--scenes " + bad_scene.string());
  EXPECT_EQ(c.code, 1);
  EXPECT_NE(c.err.find("b.json: item 0 (id \"colour\"): field \"scene\": object 1 box"), std::string::npos)
      << c.err;
  const auto other = write("o.jsonl", line("someone-else", 0));
  const CliResult d = run(base() + "--scenes " + other.string());
  EXPECT_EQ(d.code, 1);
  EXPECT_NE(d.err.find("o.jsonl: none of the 4 prediction ids has a scene"), std::string::npos) << d.err;
  const auto malformed = write("x.jsonl", line("type-only", 0) + "{\"id\": \"relation\",\n");
  const CliResult e = run(base() + "--scenes " + malformed.string());
  EXPECT_EQ(e.code, 1);
  EXPECT_NE(e.err.find("x.jsonl:2: malformed JSON"), std::string::npos) << e.err;
  EXPECT_NE(run(base() + "--scenes " + scenes_ + " --data " + dir_.path().string()).code,
            0);  // one or the other
  EXPECT_NE(run(base() + "--scenes " + (dir_ / "none.jsonl").string()).code, 0);
}

TEST_F(EvalCli, DataSetScenesBySampleId) {
  aben::data::SimulationConfig cfg;
  cfg.seed = 11;
  cfg.images = 6;
  const fs::path data = dir_ / "data";
  aben::data::simulate_dataset(cfg, data);
  const auto ds = aben::data::load_dataset(data);
  std::string preds, refs;
  for (std::size_t i = 0; i < ds.samples().size(); ++i) {
    const auto& s = ds.samples()[i];
    const std::string cand = i == 0 ? "bring me it" : s.references.front();
    preds += json{{"id", s.id}, {"candidate", cand}}.dump() + "\n";
    refs += json{{"id", s.id}, {"references", s.references}}.dump() + "\n";
  }
  const auto p = write("p.jsonl", preds), r = write("r.jsonl", refs);
  const CliResult x =
      run("-p " + p.string() + " -r " + r.string() + " --no-meteor --format json --data " + data.string());
  ASSERT_EQ(x.code, 0) << x.err;
  const json got = json::parse(x.out);
  const double n = static_cast<double>(ds.samples().size());
  EXPECT_EQ(got.at("Referential_items").get<std::size_t>(), ds.samples().size());
  EXPECT_DOUBLE_EQ(got.at("Referential_success").get<double>(), (n - 1) / n);
}

}  // namespace
