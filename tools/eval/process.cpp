#include "tools/eval/process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

namespace imp::eval {
namespace {

int open_out(const std::string& path) {
  if (path.empty()) return open("/dev/null", O_WRONLY | O_CLOEXEC);
  return open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
}

}  // namespace

ChildProcess::~ChildProcess() {
  if (running()) {
    kill(pid_, SIGKILL);
    reap(true);
  }
}

bool ChildProcess::start(const std::vector<std::string>& argv, const std::string& stdout_path,
                         const std::string& stderr_path, std::string& error) {
  if (argv.empty()) {
    error = "no program given";
    return false;
  }
  const int out = open_out(stdout_path);
  const int err = stderr_path == stdout_path ? -1 : open_out(stderr_path);
  if (out < 0 || (stderr_path != stdout_path && err < 0)) {
    error = "cannot open the output file " + (out < 0 ? stdout_path : stderr_path) + ": " +
            std::strerror(errno);
    if (out >= 0) close(out);
    if (err >= 0) close(err);
    return false;
  }
  int status_pipe[2];
  if (pipe2(status_pipe, O_CLOEXEC) != 0) {
    error = std::string("pipe: ") + std::strerror(errno);
    close(out);
    if (err >= 0) close(err);
    return false;
  }
  std::vector<std::string> copy = argv;
  std::vector<char*> cargv;
  for (std::string& s : copy) cargv.push_back(s.data());
  cargv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    error = std::string("fork: ") + std::strerror(errno);
    close(out);
    if (err >= 0) close(err);
    close(status_pipe[0]);
    close(status_pipe[1]);
    return false;
  }
  if (pid == 0) {
    close(status_pipe[0]);
    dup2(out, STDOUT_FILENO);
    dup2(err >= 0 ? err : out, STDERR_FILENO);
    const int in = open("/dev/null", O_RDONLY);
    if (in >= 0) dup2(in, STDIN_FILENO);
    // Own process group, so that a stop() reaches the child's children too.
    setpgid(0, 0);
    execvp(cargv[0], cargv.data());
    const int e = errno;
    (void)!write(status_pipe[1], &e, sizeof e);
    _exit(127);
  }
  close(out);
  if (err >= 0) close(err);
  close(status_pipe[1]);
  int child_errno = 0;
  const ssize_t n = read(status_pipe[0], &child_errno, sizeof child_errno);
  close(status_pipe[0]);
  pid_ = pid;
  exited_ = false;
  if (n == static_cast<ssize_t>(sizeof child_errno)) {
    reap(true);
    error = "cannot run " + argv[0] + ": " + std::strerror(child_errno);
    return false;
  }
  return true;
}

bool ChildProcess::reap(bool block) {
  if (pid_ <= 0 || exited_) return exited_;
  int status = 0;
  pid_t r;
  do {
    r = waitpid(pid_, &status, block ? 0 : WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r == pid_) {
    exited_ = true;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status)
                 : WIFSIGNALED(status) ? 128 + WTERMSIG(status)
                                       : -1;
  } else if (r < 0) {
    exited_ = true;  // not our child any more
  }
  return exited_;
}

bool ChildProcess::wait_for(double timeout_s) {
  if (pid_ <= 0) return true;
  if (timeout_s < 0) return reap(true);
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!reap(false)) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

void ChildProcess::stop(double grace_s) {
  if (!running()) return;
  kill(-pid_, SIGTERM);
  kill(pid_, SIGTERM);
  if (!wait_for(grace_s)) {
    kill(-pid_, SIGKILL);
    kill(pid_, SIGKILL);
    reap(true);
  }
}

int run_process(const std::vector<std::string>& argv, const std::string& stdout_path,
                const std::string& stderr_path, double timeout_s, std::string& error) {
  ChildProcess p;
  if (!p.start(argv, stdout_path, stderr_path, error)) return -1;
  if (!p.wait_for(timeout_s)) {
    p.stop();
    error = argv[0] + " did not finish within " + std::to_string(timeout_s) + " s";
    return -2;
  }
  return p.exit_code();
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

bool program_exists(const std::string& name) {
  if (name.find('/') != std::string::npos) return access(name.c_str(), X_OK) == 0;
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    const std::string p = (dir.empty() ? "." : dir) + "/" + name;
    struct stat st{};
    if (stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(p.c_str(), X_OK) == 0) {
      return true;
    }
  }
  return false;
}

}  // namespace imp::eval
