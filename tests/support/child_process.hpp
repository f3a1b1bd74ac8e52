#pragma once
// A child process of the integration tests: fork/exec with stdout and stderr to files, extra
// environment variables, signals by pid, wait with a timeout; and the "key=value ..." summary
// lines the aben tools print.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace aben::test {

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class Child {
 public:
  Child(std::vector<std::string> argv, const std::string& log_prefix,
        const std::map<std::string, std::string>& env = {})
      : argv0_(argv.at(0)), out_path_(log_prefix + ".out"), err_path_(log_prefix + ".err") {
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      const int out = ::open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = ::open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(out, 1);
      ::dup2(err, 2);
      for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
  }
  ~Child() {
    if (running()) {
      ::kill(pid_, SIGKILL);
      int st;
      ::waitpid(pid_, &st, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  bool running() {
    (void)wait_for(std::chrono::milliseconds(0));
    return pid_ > 0 && !status_;
  }
  void signal(int sig) {
    if (running()) ::kill(pid_, sig);
  }
  // The exit code (128 + n when killed by signal n), or nullopt on timeout.
  std::optional<int> wait_for(std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!status_) {
      int st = 0;
      const pid_t r = ::waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        break;
      }
      if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return status_;
  }
  // SIGTERM, then SIGKILL after `grace`; returns the exit code.
  int stop(std::chrono::milliseconds grace = std::chrono::seconds(10)) {
    signal(SIGTERM);
    if (auto rc = wait_for(grace)) return *rc;
    signal(SIGKILL);
    return wait_for(std::chrono::seconds(5)).value_or(-1);
  }
  bool wait_for_log(const std::string& text, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (err().find(text) != std::string::npos || out().find(text) != std::string::npos) return true;
      if (!running()) return err().find(text) != std::string::npos || out().find(text) != std::string::npos;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  std::string out() const { return read_file(out_path_); }
  std::string err() const { return read_file(err_path_); }
  std::string describe() const {
    return argv0_ + " (pid " + std::to_string(pid_) + ")\n--- stderr:\n" + err();
  }

 private:
  std::string argv0_, out_path_, err_path_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// "key=value" fields of the last line of `text` that has `key=`.
inline std::map<std::string, std::string> summary_fields(const std::string& text, const std::string& key) {
  std::map<std::string, std::string> out;
  std::istringstream lines(text);
  std::string line, found;
  while (std::getline(lines, line))
    if (line.find(key + "=") != std::string::npos) found = line;
  std::istringstream words(found);
  std::string w;
  while (words >> w) {
    const auto eq = w.find('=');
    if (eq != std::string::npos) out[w.substr(0, eq)] = w.substr(eq + 1);
  }
  return out;
}

}  // namespace aben::test
