// eval_bench: wall time, CPU time and peak RSS of the aben-eval process on a golden file made
// large (COPIES copies of its items, ids made unique: 50 x cases_public.json = 10,000 items), for
// --meteor nltk, --meteor 1.5 and --no-meteor, with aben-eval's own phase split (--timings).
// Prints one JSON object; each mode is the run with the best wall time of --reps (shared machine).
//   eval_bench --golden /work/shared/metrics-golden/cases_public.json [--copies 50] [--reps 5]
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "bench_util.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Run {
  double wall = 0, cpu = 0;  // seconds (CPU: user + system of the child)
  long max_rss_kb = 0;
  std::string timings;  // aben-eval's --timings line
};

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs `args` with stdout to /dev/null and stderr to `stderr_path`.
Run run_process(const std::vector<std::string>& args, const fs::path& stderr_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("eval_bench: cannot start " + args[0]);
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) != pid) throw std::runtime_error("eval_bench: wait4 failed");
  Run r;
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("eval_bench: " + args[0] + " failed: " + read_all(stderr_path));
  auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  r.cpu = seconds(usage.ru_utime) + seconds(usage.ru_stime);
  r.max_rss_kb = usage.ru_maxrss;
  r.timings = read_all(stderr_path);
  return r;
}

// "aben-eval timings (s): parse 0.07 tokenize 0.03 ... main 0.23" -> {"parse": 0.07, ...}
json parse_timings(const std::string& line) {
  json out = json::object();
  std::istringstream in(line.substr(line.find(':') + 1));
  std::string name;
  double value = 0;
  while (in >> name >> value) out[name] = value;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string golden, aben_eval = (fs::canonical("/proc/self/exe").parent_path() / "aben-eval").string();
  int copies = 50, reps = 5;
  bool no_phases = false;
  CLI::App app{"eval_bench: wall time and peak RSS of aben-eval on a large golden file"};
  app.add_option("--golden", golden, "Golden-format file to copy (cases_public.json)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--copies", copies, "Copies of its items")->capture_default_str();
  app.add_option("--reps", reps, "Runs per mode (the best wall time is reported)")->capture_default_str();
  app.add_option("--aben-eval", aben_eval, "The aben-eval program")->capture_default_str();
  app.add_flag("--no-phases", no_phases, "Do not pass --timings (an aben-eval built before it had the flag)");
  CLI11_PARSE(app, argc, argv);

  json doc = json::parse(std::ifstream(golden));
  json items = json::array();
  for (int k = 0; k < copies; ++k)
    for (auto item : doc.at("items")) {
      item["id"] = item.at("id").get<std::string>() + "-" + std::to_string(k);
      items.push_back(std::move(item));
    }
  doc["items"] = items;
  const fs::path dir = fs::temp_directory_path() / ("eval_bench." + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path input = dir / "cases.json";
  std::ofstream(input) << doc.dump();

  nlohmann::ordered_json out;
  out["cpu"] = aben::bench::cpu_name();
  out["items"] = items.size();
  out["reps"] = reps;
  out["load_average_1min_before"] = aben::bench::load_average();
  const std::vector<std::pair<std::string, std::vector<std::string>>> modes = {
      {"meteor_nltk", {"--meteor", "nltk"}},
      {"meteor_1.5", {"--meteor", "1.5"}},
      {"no_meteor", {"--no-meteor"}}};
  for (const auto& [name, flags] : modes) {
    std::vector<std::string> args = {aben_eval, "--golden", input.string(), "--format", "json", "-q"};
    if (!no_phases) args.push_back("--timings");
    args.insert(args.end(), flags.begin(), flags.end());
    Run best;
    best.wall = 1e300;
    for (int r = 0; r < reps; ++r) {
      const Run run = run_process(args, dir / "stderr.txt");
      if (run.wall < best.wall) best = run;
    }
    nlohmann::ordered_json row;
    row["wall_seconds"] = best.wall;
    row["cpu_seconds"] = best.cpu;
    row["max_rss_mb"] = static_cast<double>(best.max_rss_kb) / 1024.0;
    if (!no_phases) {
      json phases = parse_timings(best.timings);
      // Start-up: everything outside main (exec, dynamic loading, static initialisation, exit).
      if (phases.contains("main")) phases["start_up_and_exit"] = best.wall - phases["main"].get<double>();
      row["phases_seconds"] = phases;
    }
    out["modes"][name] = row;
    std::fprintf(stderr, "%-12s %.3f s wall  %.3f s CPU  %.1f MB peak RSS\n", name.c_str(), best.wall,
                 best.cpu, static_cast<double>(best.max_rss_kb) / 1024.0);
  }
  out["load_average_1min_after"] = aben::bench::load_average();
  fs::remove_all(dir);
  std::cout << out.dump(1) << std::endl;
  return 0;
}
