// Helpers for the link tests that run host and target as separate processes: the host loop
// (`--host SESSION PERIOD_MS [KEYHEX]`), spawning the test binary itself with extra arguments
// and environment, and waiting for conditions with a bound.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

namespace imp::test {

/// Publishes the link-sample topology once, then a snapshot every `period_ms`, forever.
/// Returns non-zero when no target appears within 10 s.
int run_host(std::uint64_t session, int period_ms, const char* key_hex);

/// The path of the running test binary.
[[nodiscard]] std::string self_path();

/// posix_spawn of `argv[0]` with `argv`, the environment plus `extra_env` ("NAME=value"), and
/// stdout to `stdout_fd` when ≥ 0. Returns the pid or -1.
pid_t spawn(const std::vector<std::string>& argv, const std::vector<std::string>& extra_env,
            int stdout_fd = -1);

/// SIGKILL and reap.
void kill_and_reap(pid_t pid);

template <class Pred>
bool eventually(Pred pred, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

}  // namespace imp::test
