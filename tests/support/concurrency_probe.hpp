#pragma once
// Skips for test cases that need a second thread or process where the machine cannot give one.
//
// Under qemu-user 7.2 on recent kernels (the arm64 test run of tools/test), an emulated process
// that forks gets a child that hangs before its first system call, and one that creates a thread
// hangs inside pthread_create for good. A case that needs either calls one of the macros first:
//
//   IMP_SKIP_UNLESS_FORKED_CHILDREN_RUN();  // probes: forks a child that exits, waits 2 s
//   IMP_SKIP_UNLESS_THREADS_START();        // cannot probe in-process (the probe would hang):
//                                           // skips when IMP_TEST_THREADS_HANG is set, which
//                                           // tools/test sets after probing the emulator
//
// Every such case also runs in the native build.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <thread>

namespace imp::test {

inline bool forked_children_run() {
  static const bool runs = [] {
    const pid_t child = ::fork();
    if (child < 0) return false;
    if (child == 0) ::_exit(0);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (std::chrono::steady_clock::now() < deadline) {
      int status = 0;
      if (::waitpid(child, &status, WNOHANG) == child) {
        return WIFEXITED(status) && WEXITSTATUS(status) == 0;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ::kill(child, SIGKILL);
    ::waitpid(child, nullptr, 0);
    return false;
  }();
  return runs;
}

/// What IMP_TEST_THREADS_HANG says about this machine (unset: threads start).
inline const char* threads_hang_reason() {
  return std::getenv("IMP_TEST_THREADS_HANG");
}

}  // namespace imp::test

#define IMP_SKIP_UNLESS_FORKED_CHILDREN_RUN()                                               \
  do {                                                                                      \
    if (!::imp::test::forked_children_run()) {                                              \
      GTEST_SKIP() << "a forked child process does not run here (under qemu-user it hangs " \
                      "before its first system call); this case runs in the native build";  \
    }                                                                                       \
  } while (false)

#define IMP_SKIP_UNLESS_THREADS_START()                            \
  do {                                                             \
    if (const char* reason = ::imp::test::threads_hang_reason()) { \
      GTEST_SKIP() << "a new thread would hang here (" << reason   \
                   << "); this case runs in the native build";     \
    }                                                              \
  } while (false)
