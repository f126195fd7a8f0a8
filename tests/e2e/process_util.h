// Running the CLI as a child process that a test can signal (Ctrl-C, SIGTERM), reading its
// output as it comes. e2e_util.h's run_relray() waits for the end; this one does not.
#pragma once

#include <cerrno>
#include <chrono>
#include <csignal>
#include <fcntl.h>
#include <poll.h>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace relray::e2e {

class Child {
public:
  // Starts RELRAY_CLI with `args` (no shell), stdout and stderr into one pipe.
  explicit Child(const std::vector<std::string>& args) {
    int fds[2];
    if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      dup2(fds[1], 1);
      dup2(fds[1], 2);
      close(fds[0]);
      close(fds[1]);
      std::vector<char*> argv;
      std::string cli = RELRAY_CLI;
      argv.push_back(cli.data());
      std::vector<std::string> copy = args;
      for (std::string& a : copy)
        argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(fds[1]);
    fd_ = fds[0];
  }
  ~Child() {
    if (pid_ > 0 && !waited_) {
      kill(pid_, SIGKILL);
      wait();
    }
    if (fd_ >= 0) close(fd_);
  }

  // Reads output until it contains `marker` or the child ends or `timeout_s` passes.
  bool wait_for_output(const std::string& marker, double timeout_s = 120.0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (output_.find(marker) == std::string::npos) {
      if (std::chrono::steady_clock::now() > end) return false;
      if (!read_some(100)) return output_.find(marker) != std::string::npos;
    }
    return true;
  }
  void signal(int sig) { kill(pid_, sig); }
  // Waits for the end; returns the exit code (128 + signal if it was killed by one).
  int wait() {
    while (read_some(100)) {
    }
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    waited_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  const std::string& output() const { return output_; }

private:
  // False at end of output.
  bool read_some(int timeout_ms) {
    pollfd p{fd_, POLLIN, 0};
    const int r = poll(&p, 1, timeout_ms);
    if (r <= 0) return r == 0 || errno == EINTR;
    char buf[4096];
    const ssize_t n = read(fd_, buf, sizeof buf);
    if (n <= 0) return false;
    output_.append(buf, size_t(n));
    return true;
  }
  pid_t pid_ = -1;
  int fd_ = -1;
  bool waited_ = false;
  std::string output_;
};

} // namespace relray::e2e
