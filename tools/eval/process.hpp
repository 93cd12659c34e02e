// A child process with its output in files, for the tools that run other programs
// (benchmark executables, cyclictest). POSIX fork/exec; no shell, so no quoting problems.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace imp::eval {

class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess();  ///< kills (SIGKILL) and reaps a child still running
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// Starts argv[0] (looked up in PATH) with stdout and stderr written to the given files
  /// (empty: /dev/null). Returns false with `error` set when it cannot start (fork failed, or
  /// the program does not exist: detected through a close-on-exec pipe).
  bool start(const std::vector<std::string>& argv, const std::string& stdout_path,
             const std::string& stderr_path, std::string& error);
  /// Waits up to `timeout_s` (< 0: forever). Returns true when the child has exited.
  bool wait_for(double timeout_s);
  /// SIGTERM, then SIGKILL after `grace_s`; reaps it.
  void stop(double grace_s = 1.0);

  [[nodiscard]] bool running() const { return pid_ > 0 && !exited_; }
  [[nodiscard]] pid_t pid() const { return pid_; }
  /// Exit status once exited: the code, or 128 + signal.
  [[nodiscard]] int exit_code() const { return exit_code_; }

 private:
  bool reap(bool block);
  pid_t pid_ = -1;
  bool exited_ = false;
  int exit_code_ = -1;
};

/// Runs to completion with a timeout; returns the exit code, −1 when it could not start
/// (`error` set) or −2 when it was killed at the timeout.
int run_process(const std::vector<std::string>& argv, const std::string& stdout_path,
                const std::string& stderr_path, double timeout_s, std::string& error);

/// The whole content of a file ("" when unreadable).
[[nodiscard]] std::string read_file(const std::string& path);

/// Is `name` an executable found in PATH (or an executable path)?
[[nodiscard]] bool program_exists(const std::string& name);

}  // namespace imp::eval
