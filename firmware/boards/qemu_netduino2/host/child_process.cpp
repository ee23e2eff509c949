// child_process: posix_spawnp with the output on a pipe, in a new process group.
#include "cathlab_fw/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <thread>

extern char** environ;

namespace cathlab::fw {
namespace {

int status_of(int st) { return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st); }

}  // namespace

bool ChildProcess::start(const std::vector<std::string>& args, std::string& error) {
  stop();
  int out[2];
  if (args.empty() || ::pipe2(out, O_CLOEXEC) != 0) {
    error = args.empty() ? "no program" : "pipe failed";
    return false;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, out[1], 1);
  posix_spawn_file_actions_adddup2(&fa, out[1], 2);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int rc = ::posix_spawnp(&pid_, argv[0], &fa, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&fa);
  ::close(out[1]);
  if (rc != 0) {
    ::close(out[0]);
    pid_ = -1;
    error = "cannot start " + args[0];
    return false;
  }
  out_ = out[0];
  status_ = -1;
  pending_.clear();
  return true;
}

bool ChildProcess::read_until(const std::string& marker, char end, int timeout_ms, std::string& value,
                              std::string& seen) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  std::string text = std::move(pending_);
  pending_.clear();
  while (true) {
    const auto at = text.find(marker);
    if (at != std::string::npos) {
      const auto stop = text.find(end, at + marker.size());
      if (stop != std::string::npos) {
        value = text.substr(at + marker.size(), stop - at - marker.size());
        seen = text.substr(0, stop + 1);
        pending_ = text.substr(stop + 1);
        return true;
      }
    }
    if (out_ < 0 || std::chrono::steady_clock::now() >= deadline) break;
    pollfd p{out_, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char buf[512];
    const ssize_t n = ::read(out_, buf, sizeof buf);
    if (n <= 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  seen = text;
  return false;
}

std::string ChildProcess::take_output() {
  std::string text = std::move(pending_);
  pending_.clear();
  if (out_ < 0) return text;
  for (pollfd p{out_, POLLIN, 0}; ::poll(&p, 1, 0) > 0 && (p.revents & POLLIN);) {
    char buf[512];
    const ssize_t n = ::read(out_, buf, sizeof buf);
    if (n <= 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  return text;
}

int ChildProcess::exited() {
  if (pid_ <= 0) return status_;
  int st = 0;
  if (::waitpid(pid_, &st, WNOHANG) == pid_) {
    pid_ = -1;
    status_ = status_of(st);
  }
  return pid_ > 0 ? -1 : status_;
}

void ChildProcess::signal(int sig) {
  if (pid_ > 0) ::kill(pid_, sig);
}

int ChildProcess::wait_exit(int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (exited() < 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return exited();
}

void ChildProcess::stop() {
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    int st = 0;
    if (::waitpid(pid_, &st, 0) == pid_) status_ = status_of(st);
    pid_ = -1;
  }
  if (out_ >= 0) ::close(out_);
  out_ = -1;
}

}  // namespace cathlab::fw
