#pragma once
// The four real processes over the loopback config, each test on its own partition, with a
// tiny data set, a tiny backbone checkpoint and a tiny model made by the test itself.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "../components/fixtures.hpp"
#include "support/child_process.hpp"

namespace aben::pipeline_test {

using test::Child;
using test::read_file;
using test::summary_fields;

inline std::string bin(const std::string& name) { return std::string(ABEN_BIN_DIR) + "/" + name; }

class PipelineTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    name_ = std::string(info->test_suite_name()) + "." + info->name();
    partition_ = "pipe-" + std::to_string(::getpid()) + "-" + info->name();
    dir_ = aben::testing::temp_dir("pipeline-" + std::string(info->name()));
    const auto& m = aben::testing::tiny_model();
    data_ = aben::testing::tiny_dataset();
    backbone_ = m.backbone;
    model_ = m.model;
  }
  void TearDown() override {
    if (HasFailure())
      for (auto& c : children_)
        if (c) std::cerr << "==== " << c->describe() << "\n";
    children_.clear();
  }

  Child& start(const std::string& tool, std::vector<std::string> args, const std::string& log_name,
               const std::map<std::string, std::string>& env = {}) {
    std::vector<std::string> argv{bin(tool), "--partition", partition_};
    argv.insert(argv.end(), args.begin(), args.end());
    children_.push_back(std::make_unique<Child>(argv, (dir_ / log_name).string(), env));
    return *children_.back();
  }
  Child& start_metrics(std::vector<std::string> extra = {}) {
    std::vector<std::string> a{
        "--out", (dir_ / "metrics").string(), "--runs", "1", "--threads", "1", "--instance", "metrics#1"};
    a.insert(a.end(), extra.begin(), extra.end());
    return start("aben-metrics", a, "metrics");
  }
  Child& start_encoder(const std::string& id, std::vector<std::string> extra = {}) {
    std::vector<std::string> a{"--backbone", backbone_.string(), "--instance", id};
    a.insert(a.end(), extra.begin(), extra.end());
    return start("aben-encoder", a, id);
  }
  Child& start_decoder(const std::string& id, std::vector<std::string> extra = {}) {
    std::vector<std::string> a{"--model", model_.string(), "--instance", id};
    a.insert(a.end(), extra.begin(), extra.end());
    return start("aben-decoder", a, id);
  }
  Child& start_capture(const std::string& run_id, const std::string& split, int limit,
                       const std::string& wait_for, std::vector<std::string> extra = {}) {
    std::vector<std::string> a{"--dataset",           data_.string(), "--split",  split,        "--limit",
                               std::to_string(limit), "--run-id",     run_id,     "--wait-for", wait_for,
                               "--no-progress",       "--instance",   "capture#1"};
    a.insert(a.end(), extra.begin(), extra.end());
    return start("aben-capture", a, "capture");
  }

  std::filesystem::path run_dir(const std::string& run_id) const { return dir_ / "metrics" / run_id; }
  std::vector<nlohmann::json> results(const std::string& run_id) const {
    std::vector<nlohmann::json> out;
    std::ifstream in(run_dir(run_id) / "results.jsonl");
    std::string line;
    while (std::getline(in, line))
      if (!line.empty()) out.push_back(nlohmann::json::parse(line));
    return out;
  }

  // True once `worker` has delivered a result of the run that `capture` drives (aben-metrics
  // writes results.jsonl.partial while the run goes on), false when the capture ended or 60 s
  // passed first: the moment to kill that worker mid-run, with work assigned to it.
  bool wait_for_result_from(const std::string& run_id, const std::string& worker, Child& capture) const {
    using namespace std::chrono_literals;
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    while (std::chrono::steady_clock::now() < deadline && capture.running()) {
      std::ifstream partial(run_dir(run_id) / "results.jsonl.partial");
      for (std::string line; std::getline(partial, line);)
        if (!line.empty() && nlohmann::json::parse(line).at("worker_id") == worker) return true;
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }

  std::string name_, partition_;
  std::filesystem::path dir_, data_, backbone_, model_;
  std::vector<std::unique_ptr<Child>> children_;
};

}  // namespace aben::pipeline_test
