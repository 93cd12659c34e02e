#include "tests/target/dds/link_processes.hpp"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

#include "host/publish/host_publisher.hpp"
#include "shared/rt/clock.hpp"
#include "tests/target/dds/link_samples.hpp"

extern char** environ;

namespace imp::test {

int run_host(std::uint64_t session, int period_ms, const char* key_hex) {
  host::PublisherConfig pc;
  if (key_hex != nullptr) {
    std::string err;
    pc.key = auth::parse_key_hex(key_hex, &err);
    if (!pc.key) {
      std::fprintf(stderr, "host: %s\n", err.c_str());
      return 2;
    }
  }
  host::HostPublisher pub(pc);
  auto s = make_link_samples(session);
  if (!pub.wait_for_target(10'000'000'000)) {
    std::fprintf(stderr, "host: no target matched\n");
    return 3;
  }
  pub.publish_topology(s->patch->topology);
  for (std::uint64_t seq = 1;; ++seq) {
    const std::int64_t now = rt::monotonic_ns();
    set_snapshot(*s, seq, now - 10'000'000);
    s->snapshot->header.publish_time_ns = now;
    pub.publish_snapshot(*s->snapshot);
    std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
  }
}

std::string self_path() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("/proc/self/exe");
}

pid_t spawn(const std::vector<std::string>& args, const std::vector<std::string>& extra_env,
            int stdout_fd) {
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (auto& s : a)
    argv.push_back(s.data());
  argv.push_back(nullptr);
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    bool overridden = false;
    for (const auto& x : extra_env) {
      const auto eq = x.find('=');
      if (entry.compare(0, eq + 1, x, 0, eq + 1) == 0) overridden = true;
    }
    if (!overridden) env.push_back(entry);
  }
  env.insert(env.end(), extra_env.begin(), extra_env.end());
  std::vector<char*> envp;
  for (auto& s : env)
    envp.push_back(s.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  if (stdout_fd >= 0) posix_spawn_file_actions_adddup2(&fa, stdout_fd, STDOUT_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

void kill_and_reap(pid_t pid) {
  if (pid <= 0) return;
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
}

}  // namespace imp::test
