#pragma once
// A `wheg` subcommand as a real child process for the end-to-end tests: stdout and stderr
// merged into one pipe that a thread reads line by line, so a test can wait for a line.

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace wheg::app::testing {

class ChildProcess {
 public:
  // Starts `program` with `args` (argv[1..]). Throws std::runtime_error when fork fails.
  ChildProcess(const std::string& program, const std::vector<std::string>& args);
  ~ChildProcess();  // SIGKILL and reap, if still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  void signal(int signal_number) const;
  // The first line (from the start) for which `match` holds, waiting up to `timeout`.
  std::optional<std::string> wait_for_line(const std::function<bool(const std::string&)>& match,
                                           std::chrono::milliseconds timeout) const;
  // Every line so far.
  std::vector<std::string> lines() const;
  std::string output() const;  // for failure messages
  // True while the process has not exited (reaps it when it has).
  bool running();
  // The exit code (or 128 + signal), waiting up to `timeout`; nullopt if still running.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout);

 private:
  void read_output();

  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::optional<int> exit_code_;
  mutable std::mutex mutex_;
  std::vector<std::string> lines_;
  std::thread reader_;
};

}  // namespace wheg::app::testing
