// launch_scripts/pipeline.sh end to end with the tiny fixtures (no build, no shipped model),
// and its trap: on Ctrl-C every process it started is gone.
#include <dirent.h>
#include <gtest/gtest.h>

#include <chrono>
#include <regex>
#include <set>

#include "aben/dds/dds.hpp"
#include "aben/model/aben.hpp"
#include "aben/model/listener.hpp"
#include "pipeline_fixture.hpp"

namespace aben::pipeline_test {
namespace {

using namespace std::chrono_literals;

std::map<std::string, std::string> script_env(const PipelineTest& t, const std::filesystem::path& data,
                                              const std::filesystem::path& model,
                                              const std::filesystem::path& backbone,
                                              const std::filesystem::path& out) {
  (void)t;
  return {{"ABEN_SKIP_BUILD", "1"},        {"ABEN_BUILD", ABEN_BINARY_DIR},
          {"DATA", data.string()},         {"MODEL", model.string()},
          {"BACKBONE", backbone.string()}, {"SPLIT", "train"},
          {"OUT", out.string()},           {"VIZ_COUNT", "1"}};
}

// Children of `pid` (from /proc/<n>/stat).
std::set<int> children_of(int pid) {
  std::set<int> out;
  DIR* d = ::opendir("/proc");
  if (!d) return out;
  while (dirent* e = ::readdir(d)) {
    const int n = std::atoi(e->d_name);
    if (n <= 0) continue;
    const std::string stat = read_file("/proc/" + std::string(e->d_name) + "/stat");
    const auto close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state;
    int ppid;
    if (rest >> state >> ppid && ppid == pid) out.insert(n);
  }
  ::closedir(d);
  return out;
}

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

bool alive(int pid) {
  return ::kill(pid, 0) == 0 &&
         read_file("/proc/" + std::to_string(pid) + "/stat").find(") Z") == std::string::npos;
}

TEST_F(PipelineTest, PipelineScriptPrintsExamplesTableAndPictures) {
  auto env = script_env(*this, data_, model_, backbone_, dir_ / "run");
  env["LIMIT"] = "6";
  env["PARTITION"] = partition_;  // taken from the environment
  Child script({"bash", std::string(ABEN_SOURCE_DIR) + "/launch_scripts/pipeline.sh", "--no-progress"},
               (dir_ / "script").string(), env);
  ASSERT_EQ(script.wait_for(240s), 0) << script.describe() << script.out();
  const std::string out = script.out();
  EXPECT_EQ(first_line(out), "partition " + partition_) << out;
  EXPECT_NE(out.find("== examples (generated | references)"), std::string::npos) << out;
  EXPECT_NE(out.find("ref: "), std::string::npos);
  EXPECT_NE(out.find("CIDEr"), std::string::npos);
  EXPECT_NE(out.find("(6 of 6 queries"), std::string::npos) << out;
  EXPECT_NE(out.find("model file: " + model_.string() + ", "), std::string::npos) << out;
  EXPECT_NE(out.find("(" + std::to_string(std::filesystem::file_size(model_)) + " bytes)"), std::string::npos)
      << out;
  EXPECT_NE(out.find("attention pictures:"), std::string::npos) << out << script.err();
  EXPECT_NE(out.find(".png"), std::string::npos);
}

// LISTENER=: the decoders rerank the beam with the listener and publish what the offline
// `aben-train --evaluate --rerank listener` keeps. The listener prefers the least likely candidate
// (a huge negative log-prob weight), so the reranking shows.
TEST_F(PipelineTest, PipelineScriptWithAListenerEqualsTheOfflineRerankedDecode) {
  const auto config = model::load_model(model_).config;
  model::ListenerConfig lc = model::ListenerConfig::for_model(config);
  lc.hash_dim = 32;
  lc.hidden = 4;
  lc.hidden2 = 3;
  lc.log_prob_weight = -1e6;
  const auto listener = dir_ / "listener.ckpt";
  model::Listener(lc).save(listener);
  auto env = script_env(*this, data_, model_, backbone_, dir_ / "run");
  env["LIMIT"] = "6";
  env["PARTITION"] = partition_;
  env["RUN_ID"] = "reranked";
  env["VIZ_COUNT"] = "0";
  env["LISTENER"] = listener.string();
  Child script({"bash", std::string(ABEN_SOURCE_DIR) + "/launch_scripts/pipeline.sh", "--no-progress"},
               (dir_ / "script").string(), env);
  ASSERT_EQ(script.wait_for(240s), 0) << script.describe() << script.out();
  EXPECT_NE(script.out().find("reranked by " + listener.string()), std::string::npos) << script.out();
  Child offline({std::string(ABEN_BINARY_DIR) + "/bin/aben-train", "--evaluate", model_.string(), "--data",
                 data_.string(), "--backbone", backbone_.string(), "--split", "train", "--beam", "8",
                 "--rerank", "listener", "--listener", listener.string(), "--predictions",
                 (dir_ / "offline.jsonl").string(), "--no-progress"},
                (dir_ / "offline").string());
  ASSERT_EQ(offline.wait_for(240s), 0) << offline.describe() << offline.err();
  std::map<std::string, std::string> expected;
  std::istringstream lines(read_file((dir_ / "offline.jsonl").string()));
  for (std::string l; std::getline(lines, l);) {
    const auto j = nlohmann::json::parse(l);
    expected[j.at("id").get<std::string>()] = j.at("candidate").get<std::string>();
  }
  std::istringstream results(read_file((dir_ / "run/reranked/results.jsonl").string()));
  int compared = 0;
  for (std::string l; std::getline(results, l);) {
    const auto j = nlohmann::json::parse(l);
    const auto id = j.at("sample_id").get<std::string>();
    ASSERT_TRUE(expected.count(id)) << id;
    EXPECT_EQ(j.at("candidate").get<std::string>(), expected[id]) << id;
    ++compared;
  }
  EXPECT_EQ(compared, 6);
}

// Issue #19: without SECURE=1, a forged RUN_END with a wrong count gives a report marked
// incomplete, and the script exits non-zero.
TEST_F(PipelineTest, PipelineScriptExitsNonZeroOnAForgedRunEnd) {
  // Run markers are transient-local: aben-metrics, started by the script, gets this one.
  dds::Participant p;
  dds::Topic<msg::RunControl> topic(p);
  dds::Writer<msg::RunControl> forged(p, topic, dds::writer_qos(dds::topics::kRunControl), {partition_});
  msg::RunControl end;
  end.run_id = "scripted";
  end.kind = msg::RunControlKind::kEnd;
  end.query_count = 1;  // the run has 4
  forged.write(end);
  auto env = script_env(*this, data_, model_, backbone_, dir_ / "run");
  env["LIMIT"] = "4";
  env["PARTITION"] = partition_;
  env["RUN_ID"] = "scripted";
  env["VIZ_COUNT"] = "0";
  Child script({"bash", std::string(ABEN_SOURCE_DIR) + "/launch_scripts/pipeline.sh", "--no-progress"},
               (dir_ / "script").string(), env);
  const auto rc = script.wait_for(240s);
  ASSERT_TRUE(rc.has_value()) << script.describe();
  EXPECT_EQ(*rc, 3) << script.describe() << script.out();
  EXPECT_NE(script.out().find("INCOMPLETE"), std::string::npos) << script.out();
  EXPECT_NE(script.err().find("the report is INCOMPLETE"), std::string::npos) << script.err();
  const auto report = nlohmann::json::parse(read_file((dir_ / "run/scripted/report.json").string()));
  EXPECT_EQ(report.at("complete"), false) << report.dump();
}

TEST_F(PipelineTest, PipelineScriptStopsEveryProcessOnCtrlC) {
  auto env = script_env(*this, data_, model_, backbone_, dir_ / "run");
  env["RATE"] = "2";  // slow: the run is still going when we interrupt it
  Child script({"bash", std::string(ABEN_SOURCE_DIR) + "/launch_scripts/pipeline.sh", "--no-progress"},
               (dir_ / "script").string(), env);
  std::set<int> kids;
  const auto deadline = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < deadline) {
    kids = children_of(script.pid());
    // The capture's info lines go to its log only (the console shows its progress and warnings).
    if (kids.size() >= 4 &&
        read_file((dir_ / "run/capture.log").string()).find("waiting for components") != std::string::npos)
      break;
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_GE(kids.size(), 4u) << script.describe();
  // No PARTITION given: a random one of 64 bits, on the first line.
  const std::string line = first_line(script.out());
  EXPECT_TRUE(std::regex_match(line, std::regex("partition aben-[0-9a-f]{16}"))) << line;
  std::this_thread::sleep_for(2s);
  script.signal(SIGINT);
  const auto rc = script.wait_for(30s);
  ASSERT_TRUE(rc.has_value()) << script.describe();
  EXPECT_NE(*rc, 0);
  for (int k : kids) EXPECT_FALSE(alive(k)) << "child " << k << " still runs";
  // The interrupted run has no final files: only .partial ones (docs/reliability.md).
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir_ / "run"))
    for (const char* name : {"results.jsonl", "report.json", "report.csv"})
      EXPECT_NE(e.path().filename(), name) << e.path();
}

}  // namespace
}  // namespace aben::pipeline_test
