#include "aben/dds/waitset.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <string>

#include "aben/dds/error.hpp"

namespace aben::dds {

GuardCondition::GuardCondition(const Participant& participant)
    : entity_(check(dds_create_guardcondition(participant.handle()), "dds_create_guardcondition")) {}

void GuardCondition::set(bool triggered) {
  check(dds_set_guardcondition(entity_.handle(), triggered), "dds_set_guardcondition");
}

bool GuardCondition::triggered() const {
  bool t = false;
  check(dds_read_guardcondition(entity_.handle(), &t), "dds_read_guardcondition");
  return t;
}

WaitSet::WaitSet(const Participant& participant)
    : entity_(check(dds_create_waitset(participant.handle()), "dds_create_waitset")) {}

WaitSet::WaitSet() : entity_(check(dds_create_waitset(DDS_CYCLONEDDS_HANDLE), "dds_create_waitset")) {}

void WaitSet::attach(dds_entity_t entity, dds_attach_t token) {
  check(dds_waitset_attach(entity_.handle(), entity, token), "dds_waitset_attach");
  attached_.push_back(entity);
}

void WaitSet::detach(dds_entity_t entity) {
  check(dds_waitset_detach(entity_.handle(), entity), "dds_waitset_detach");
  attached_.erase(std::remove(attached_.begin(), attached_.end(), entity), attached_.end());
}

std::vector<dds_attach_t> WaitSet::wait(std::chrono::nanoseconds timeout) {
  std::vector<dds_attach_t> triggered(std::max<std::size_t>(attached_.size(), 1));
  const dds_return_t n =
      check(dds_waitset_wait(entity_.handle(), triggered.data(), triggered.size(), timeout.count()),
            "dds_waitset_wait");
  triggered.resize(std::min<std::size_t>(static_cast<std::size_t>(n), triggered.size()));
  return triggered;
}

namespace {
std::atomic<int> g_signal_pipe{-1};
struct sigaction g_old_int, g_old_term;

extern "C" void on_shutdown_signal(int sig) {
  const int fd = g_signal_pipe.load();
  if (fd >= 0) {
    const unsigned char byte = static_cast<unsigned char>(sig);
    const int saved = errno;
    (void)!::write(fd, &byte, 1);
    errno = saved;
  }
}
}  // namespace

ShutdownSignal::ShutdownSignal(const Participant& participant) : guard_(participant) {
  if (::pipe2(pipe_, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("ShutdownSignal: pipe2 failed: ") + std::strerror(errno));
  int expected = -1;
  if (!g_signal_pipe.compare_exchange_strong(expected, pipe_[1])) {
    ::close(pipe_[0]);
    ::close(pipe_[1]);
    throw std::logic_error("ShutdownSignal: another instance is already installed");
  }
  struct sigaction sa {};
  sa.sa_handler = on_shutdown_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
  watcher_ = std::thread([this] { watch(); });
}

ShutdownSignal::~ShutdownSignal() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
  g_signal_pipe.store(-1);
  const unsigned char stop = 0;  // 0 = stop the watcher, not a signal
  (void)!::write(pipe_[1], &stop, 1);
  if (watcher_.joinable()) watcher_.join();
  ::close(pipe_[0]);
  ::close(pipe_[1]);
}

void ShutdownSignal::request() {
  requested_ = true;
  guard_.set(true);
}

void ShutdownSignal::watch() {
  for (;;) {
    unsigned char byte = 0;
    const ssize_t n = ::read(pipe_[0], &byte, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0 || byte == 0) return;
    signal_ = byte;
    requested_ = true;
    try {
      guard_.set(true);
    } catch (...) {
      // The guard condition is gone only during teardown; nothing left to wake.
    }
  }
}

}  // namespace aben::dds
