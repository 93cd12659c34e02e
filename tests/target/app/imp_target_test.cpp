// imp-target end to end, as a separate process: the demo files written by --write-demo, loaded
// back through [input] source = "files", 2 s of the real-time loop against the loopback
// actuators; a SIGINT shutdown; bad options and configuration files.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "tests/target/bus/temp_dir.hpp"

namespace {

struct Result {
  int status = -1;
  std::string out;
};

/// Runs `imp-target args` through the shell, capturing stdout and stderr.
Result run(const std::string& args) {
  Result r;
  const std::string cmd = std::string(IMP_TARGET_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr)
    r.out += buf.data();
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

TEST(ImpTarget, RunsFileLoadedBalloonAgainstLoopbackActuatorsAndShutsDownCleanly) {
  imp::test::TempDir dir;
  ASSERT_EQ(run("--write-demo " + dir.file(".")).status, 0);
  std::ofstream(dir.file("t.toml")) << "seconds = 2.0\nstatus_period = 0.5\n"
                                       "[input]\nsource = \"files\"\n"
                                       "topology_file = \"topology.txt\"\n"
                                       "snapshot_file = \"snapshots.bin\"\n"
                                       "[task]\nkind = \"circle\"\nspace = \"dcs\"\n";
  const Result r = run("--config " + dir.file("t.toml"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("fixed memory footprint:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("input: files"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("TRACKING"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wake-up latency"), std::string::npos) << r.out;
  // About 400 ticks in 2 s, and every actuator got its exit-motor-mode frame.
  unsigned long long ticks = 0;
  ASSERT_EQ(std::sscanf(r.out.c_str() + r.out.find("ticks "), "ticks %llu", &ticks), 1);
  EXPECT_GT(ticks, 300u);
  EXPECT_LT(ticks, 450u);
  EXPECT_NE(r.out.find("exit 5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fault none"), std::string::npos) << r.out;
}

TEST(ImpTarget, SigintStopsWithExitFrames) {
  imp::test::TempDir dir;
  const std::string log = dir.file("log.txt");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = std::string(IMP_TARGET_EXE) + " --seconds 0 > " + log + " 2>&1";
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int st = 0;
  ASSERT_EQ(waitpid(pid, &st, 0), pid);
  std::ifstream in(log);
  const std::string out((std::istreambuf_iterator<char>(in)), {});
  ASSERT_TRUE(WIFEXITED(st)) << out;
  EXPECT_EQ(WEXITSTATUS(st), 0) << out;
  EXPECT_NE(out.find("stopped by signal"), std::string::npos) << out;
  EXPECT_NE(out.find("exit 5"), std::string::npos) << out;
}

TEST(ImpTarget, BadOptionsAndFilesAreReportedWithExitCodeTwo) {
  imp::test::TempDir dir;
  Result r = run("--frobnicate");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("unknown option '--frobnicate'"), std::string::npos) << r.out;
  r = run("--seconds abc");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--seconds"), std::string::npos) << r.out;
  std::ofstream(dir.file("bad.toml")) << "[controller.modes]\nstale_after = 5.0\nhold_after = 1.0\n"
                                         "[task]\nkind = \"zigzag\"\n";
  r = run("--config " + dir.file("bad.toml"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("controller.modes.hold_after"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("task.kind"), std::string::npos) << r.out;
  std::ofstream(dir.file("missing.toml"))
      << "[input]\nsource = \"files\"\ntopology_file = \"nope.txt\"\n"
         "snapshot_file = \"nope.bin\"\n";
  r = run("--config " + dir.file("missing.toml"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("nope.txt: cannot open"), std::string::npos) << r.out;
  r = run("--help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--can SPEC"), std::string::npos);
}

}  // namespace
