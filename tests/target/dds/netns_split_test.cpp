// Host and target on two "machines": network namespaces joined by a veth pair, each side with a
// Cyclone configuration naming its veth interface and the other side as its only unicast peer
// (no multicast, no loopback). Checks that snapshots flow, that bringing the link down is seen
// as a dead host (deadline, liveliness) and that tracking resumes when the link comes back.
//
// Needs root and `ip netns`; skips with a message otherwise. Bounded: about 10 s, 60 s at most.
// The binary is also both sides: `--host …` (link_processes.hpp) and `--split-target`.
#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "target/dds/target_link.hpp"
#include "tests/target/dds/link_processes.hpp"

namespace {

using imp::test::eventually;

int sh(const std::string& cmd) {
  const int rc = std::system((cmd + " >/dev/null 2>&1").c_str());
  return rc;
}

// " reason=count" for every reason rejected more often than in `before`.
std::string rejections(const imp::link::LinkCounters& c, const imp::link::RejectCounters& before) {
  std::string out;
  for (std::size_t r = 0; r < c.rejected.size(); ++r) {
    if (c.rejected[r] > before[r]) {
      out += " " + std::string(imp::link::to_string(static_cast<imp::link::RejectReason>(r))) +
             "=" + std::to_string(c.rejected[r] - before[r]);
    }
  }
  return out;
}

// ---- the target process: prints READY, LOST <s>, BACK as things happen ----
int run_split_target() {
  std::atomic<std::uint64_t> snapshots{0};
  imp::link::LinkHooks hooks;
  hooks.on_snapshot = [&](const imp::proto::snapshot::Snapshot&, const imp::geo::PatchState&) {
    ++snapshots;
    return true;
  };
  imp::link::LinkConfig cfg;
  imp::link::TargetLink link(cfg, hooks);
  link.start();
  const auto say = [](const std::string& s) {
    std::printf("%s\n", s.c_str());
    std::fflush(stdout);
  };
  if (!eventually([&] { return snapshots.load() >= 20; }, 30.0)) {
    say("FAIL no snapshots");
    return 1;
  }
  // Snapshots that overtake the (reliable) topology at start-up are rightly rejected as
  // "no topology": DDS orders samples within a topic, not across topics. Count from here on.
  const imp::link::LinkCounters at_ready = link.counters();
  say("READY " + std::to_string(snapshots.load()) + rejections(at_ready, {}));
  // The parent brings the link down now.
  const auto t0 = std::chrono::steady_clock::now();
  if (!eventually([&] { return !link.host_alive(); }, 10.0)) {
    say("FAIL host never lost");
    return 1;
  }
  const double lost_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::uint64_t at_loss = snapshots.load();
  say("LOST " + std::to_string(lost_s));
  if (!eventually([&] { return snapshots.load() >= at_loss + 10 && link.host_alive(); }, 20.0)) {
    say("FAIL no snapshots after the link came back");
    return 1;
  }
  // "BACK <rejected since READY>" and, for a diagnosis, the reason of each.
  const imp::link::LinkCounters c = link.counters();
  say("BACK " + std::to_string(c.rejected_total() - at_ready.rejected_total()) +
      rejections(c, at_ready.rejected));
  link.stop();
  return 0;
}

std::string cyclone_config(const std::string& iface, const std::string& peer) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<CycloneDDS xmlns=\"https://cdds.io/config\"><Domain Id=\"any\"><General>"
         "<Interfaces><NetworkInterface name=\"" +
         iface +
         "\" multicast=\"false\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast><MaxMessageSize>65500B</MaxMessageSize>"
         "</General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
         "<MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>"
         "<Peers><Peer Address=\"" +
         peer + "\"/></Peers></Discovery></Domain></CycloneDDS>\n";
}

class NetnsSplit : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "needs root (ip netns, veth): skipped";
    if (sh("command -v ip") != 0) GTEST_SKIP() << "iproute2 `ip` not found: skipped";
    const std::string id = std::to_string(getpid() % 100000);
    ns_host_ = "imph" + id;
    ns_target_ = "impt" + id;
    const int net = 1 + getpid() % 250;
    ip_host_ = "10.213." + std::to_string(net) + ".1";
    ip_target_ = "10.213." + std::to_string(net) + ".2";
    if (sh("ip netns add " + ns_host_) != 0) GTEST_SKIP() << "ip netns add failed: skipped";
    created_ = true;
    const bool ok =
        sh("ip netns add " + ns_target_) == 0 &&
        sh("ip link add " + ns_host_ + " type veth peer name " + ns_target_) == 0 &&
        sh("ip link set " + ns_host_ + " netns " + ns_host_) == 0 &&
        sh("ip link set " + ns_target_ + " netns " + ns_target_) == 0 &&
        sh("ip -n " + ns_host_ + " addr add " + ip_host_ + "/24 dev " + ns_host_) == 0 &&
        sh("ip -n " + ns_target_ + " addr add " + ip_target_ + "/24 dev " + ns_target_) == 0 &&
        sh("ip -n " + ns_host_ + " link set " + ns_host_ + " up") == 0 &&
        sh("ip -n " + ns_target_ + " link set " + ns_target_ + " up") == 0 &&
        sh("ip -n " + ns_host_ + " link set lo up") == 0 &&
        sh("ip -n " + ns_target_ + " link set lo up") == 0;
    if (!ok) GTEST_SKIP() << "could not build the veth link between namespaces: skipped";
    host_xml_ = "/tmp/imp_split_host_" + id + ".xml";
    target_xml_ = "/tmp/imp_split_target_" + id + ".xml";
    std::ofstream(host_xml_) << cyclone_config(ns_host_, ip_target_);
    std::ofstream(target_xml_) << cyclone_config(ns_target_, ip_host_);
  }
  void TearDown() override {
    imp::test::kill_and_reap(host_pid_);
    imp::test::kill_and_reap(target_pid_);
    if (pipe_[0] >= 0) close(pipe_[0]);
    if (created_) {
      sh("ip netns del " + ns_host_);
      sh("ip netns del " + ns_target_);
      std::remove(host_xml_.c_str());
      std::remove(target_xml_.c_str());
    }
  }
  // Reads one line from the target within `seconds` ("" on timeout or EOF).
  std::string read_line(double seconds) {
    std::string line;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{pipe_[0], POLLIN, 0};
      if (poll(&p, 1, 50) <= 0) continue;
      char c = 0;
      if (read(pipe_[0], &c, 1) != 1) return line;
      if (c == '\n') return line;
      line += c;
    }
    return line;
  }
  std::string ns_host_, ns_target_, ip_host_, ip_target_, host_xml_, target_xml_;
  bool created_ = false;
  pid_t host_pid_ = -1;
  pid_t target_pid_ = -1;
  int pipe_[2] = {-1, -1};
};

TEST_F(NetnsSplit, SnapshotsCrossTheLinkAndALinkDownIsADeadHost) {
  const std::string self = imp::test::self_path();
  ASSERT_EQ(pipe(pipe_), 0);
  target_pid_ = imp::test::spawn({"ip", "netns", "exec", ns_target_, self, "--split-target"},
                                 {"CYCLONEDDS_URI=file://" + target_xml_}, pipe_[1]);
  close(pipe_[1]);
  pipe_[1] = -1;
  ASSERT_GT(target_pid_, 0);
  host_pid_ = imp::test::spawn({"ip", "netns", "exec", ns_host_, self, "--host", "4242", "33"},
                               {"CYCLONEDDS_URI=file://" + host_xml_});
  ASSERT_GT(host_pid_, 0);

  const std::string ready = read_line(30.0);
  ASSERT_EQ(ready.rfind("READY", 0), 0U) << "target said: '" << ready << "'";
  ASSERT_EQ(sh("ip -n " + ns_host_ + " link set " + ns_host_ + " down"), 0);
  const std::string lost = read_line(15.0);
  ASSERT_EQ(lost.rfind("LOST", 0), 0U) << "target said: '" << lost << "'";
  const double lost_s = std::atof(lost.c_str() + 5);
  std::printf("split: link down → host lost after %.3f s\n", lost_s);
  EXPECT_LE(lost_s, 3.0);
  ASSERT_EQ(sh("ip -n " + ns_host_ + " link set " + ns_host_ + " up"), 0);
  const std::string back = read_line(25.0);
  ASSERT_EQ(back.rfind("BACK", 0), 0U) << "target said: '" << back << "'";
  EXPECT_EQ(back, "BACK 0") << "no sample was rejected";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 4 && std::strcmp(argv[1], "--host") == 0) {
    return imp::test::run_host(std::strtoull(argv[2], nullptr, 0), std::atoi(argv[3]),
                               argc >= 5 ? argv[4] : nullptr);
  }
  if (argc >= 2 && std::strcmp(argv[1], "--split-target") == 0) return run_split_target();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
