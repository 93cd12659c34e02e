// The target's DDS link against a host in another process (real UDP over the loopback
// configuration) and against in-process publishers of bad samples:
//   - topology + snapshots accepted and handed to the hooks, status published to the host;
//   - kill -9 of the host → the snapshot writer's loss is noticed within the liveliness lease
//     (and deadline), and a new host session re-sends its topology, accepted without restart;
//   - every kind of malformed, unauthenticated and replayed sample is counted and never
//     reaches the hooks;
//   - with a key: signed samples pass, unsigned and replayed ones are rejected.
// The same binary is the host process: `target_link_test --host SESSION PERIOD_MS [KEYHEX]`.
#include "target/dds/target_link.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "host/publish/host_publisher.hpp"
#include "shared/dds/signing.hpp"
#include "shared/rt/clock.hpp"
#include "tests/target/dds/link_processes.hpp"
#include "tests/target/dds/link_samples.hpp"

namespace imp::link {
namespace {

using Clock = std::chrono::steady_clock;

std::string g_self;

pid_t spawn_host(std::uint64_t session, int period_ms, const std::string& key_hex = "") {
  std::vector<std::string> args = {g_self, "--host", std::to_string(session),
                                   std::to_string(period_ms)};
  if (!key_hex.empty()) args.push_back(key_hex);
  return test::spawn(args, {});
}

void kill_host(pid_t pid) {
  test::kill_and_reap(pid);
}

// ---- the target side ----

struct Recorder {
  std::mutex m;
  std::vector<std::uint64_t> topology_sessions;
  std::atomic<std::uint64_t> snapshots{0};
  std::atomic<std::uint64_t> last_session{0};
  std::atomic<std::uint64_t> last_sequence{0};
  std::atomic<std::uint64_t> tasks{0};
  std::atomic<int> liveliness_lost{0};

  LinkHooks hooks() {
    LinkHooks h;
    h.on_topology = [this](const geo::PatchTopology& t) {
      std::lock_guard<std::mutex> l(m);
      topology_sessions.push_back(t.session_id);
      return true;
    };
    h.on_snapshot = [this](const proto::snapshot::Snapshot& s, const geo::PatchState& st) {
      EXPECT_EQ(st.vertex_count, s.header.vertex_count);
      last_session = s.header.session_id;
      last_sequence = s.header.sequence;
      ++snapshots;
      return true;
    };
    h.on_task = [this](const ReceivedTask&) {
      ++tasks;
      return true;
    };
    h.fill_status = [](proto::dds::ControllerStatus& s) { s.mode = 1; };
    h.on_host_liveliness = [this](bool alive) {
      if (!alive) ++liveliness_lost;
    };
    return h;
  }
  std::vector<std::uint64_t> sessions() {
    std::lock_guard<std::mutex> l(m);
    return topology_sessions;
  }
};

using test::eventually;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

TEST(TargetLink, FollowsAHostProcessSurvivesKillDashNineAndAcceptsANewSession) {
  Recorder rec;
  LinkConfig cfg;
  cfg.validation.max_clock_offset_ns = 2'000'000'000;  // one PC: the clocks are shared
  TargetLink link(cfg, rec.hooks());
  link.start();

  const pid_t host_a = spawn_host(0xA11CE, 33);
  ASSERT_GT(host_a, 0);
  ASSERT_TRUE(eventually([&] { return rec.snapshots.load() >= 20; }, 20.0))
      << "snapshots accepted: " << rec.snapshots.load()
      << ", rejected: " << link.counters().rejected_total();
  EXPECT_TRUE(link.host_alive());
  ASSERT_EQ(rec.sessions().size(), 1U);
  EXPECT_EQ(rec.sessions()[0], 0xA11CEU);
  EXPECT_EQ(rec.last_session.load(), 0xA11CEU);
  // Only snapshots that overtook the first topology (see below) may have been rejected.
  const LinkCounters first = link.counters();
  EXPECT_EQ(first.rejected_total(),
            first.rejected[static_cast<std::size_t>(RejectReason::kNoTopology)]);

  // kill -9: no goodbye on the wire; liveliness (lease 0.5 s) and deadline (0.2 s) tell.
  const auto t_kill = Clock::now();
  kill_host(host_a);
  const std::uint64_t before = rec.snapshots.load();
  ASSERT_TRUE(eventually([&] { return link.counters().deadline_missed >= 1; }, 3.0));
  const double t_deadline = seconds_since(t_kill);
  ASSERT_TRUE(eventually([&] { return !link.host_alive(); }, 15.0));
  const double t_dead = seconds_since(t_kill);
  std::printf("kill -9 host: deadline missed after %.3f s, liveliness lost after %.3f s\n",
              t_deadline, t_dead);
  EXPECT_LE(t_deadline, 1.0);
  EXPECT_LE(t_dead, 3.0) << "the lease is 0.5 s";
  EXPECT_GE(rec.liveliness_lost.load(), 1);
  EXPECT_LE(rec.snapshots.load(), before + 2);

  // A new host session: its topology is re-sent, accepted, and its snapshots follow.
  const pid_t host_b = spawn_host(0xB0B, 33);
  ASSERT_GT(host_b, 0);
  ASSERT_TRUE(eventually([&] { return rec.last_session.load() == 0xB0BU; }, 20.0));
  const std::uint64_t at_b = rec.snapshots.load();
  ASSERT_TRUE(eventually([&] { return rec.snapshots.load() >= at_b + 10; }, 10.0));
  EXPECT_TRUE(link.host_alive());
  const auto sessions = rec.sessions();
  ASSERT_EQ(sessions.size(), 2U);
  EXPECT_EQ(sessions[1], 0xB0BU);
  // Each session's first snapshots may overtake its (reliable) topology — DDS orders samples
  // within a topic, not across topics — and are then rightly rejected as another session's or as
  // topology-less. How many depends on scheduling (a loaded CI machine delayed 7), so the test
  // asserts what must hold instead: nothing else is rejected, and rejections stop once the
  // topology is in.
  const LinkCounters c = link.counters();
  const auto overtaken_of = [](const LinkCounters& k) {
    return k.rejected[static_cast<std::size_t>(RejectReason::kSession)] +
           k.rejected[static_cast<std::size_t>(RejectReason::kNoTopology)];
  };
  EXPECT_EQ(c.rejected_total() - overtaken_of(c), 0U);
  const std::uint64_t at_c = rec.snapshots.load();
  ASSERT_TRUE(eventually([&] { return rec.snapshots.load() >= at_c + 10; }, 10.0));
  EXPECT_EQ(link.counters().rejected_total(), c.rejected_total())
      << "snapshots were rejected after the session's topology had been accepted";
  kill_host(host_b);
  link.stop();
  EXPECT_GT(link.counters().status_published, 10U) << "50 Hz status while running";
}

// In-process host for crafted samples (a separate participant; Cyclone delivers in-process).
class LinkBadInput : public ::testing::Test {
 protected:
  void start(std::optional<auth::Key> key_target, std::optional<auth::Key> key_host) {
    LinkConfig cfg;
    cfg.validation.key = key_target;
    link_ = std::make_unique<TargetLink>(cfg, rec_.hooks());
    host::PublisherConfig pc;
    pc.key = key_host;
    pub_ = std::make_unique<host::HostPublisher>(pc);
    ASSERT_TRUE(pub_->wait_for_target(10'000'000'000));
    link_->start();
  }
  void TearDown() override {
    if (link_) link_->stop();
  }
  std::uint64_t rejected(RejectReason r) {
    return link_->counters().rejected[static_cast<std::size_t>(r)];
  }
  bool wait_total(std::uint64_t accepted_and_rejected) {
    return eventually(
        [&] {
          const LinkCounters c = link_->counters();
          return c.rejected_total() + c.accepted_topologies + c.accepted_snapshots +
                     c.accepted_tasks >=
                 accepted_and_rejected;
        },
        10.0);
  }
  Recorder rec_;
  std::unique_ptr<TargetLink> link_;
  std::unique_ptr<host::HostPublisher> pub_;
};

TEST_F(LinkBadInput, EveryMalformedSampleIsCountedAndNeverReachesTheController) {
  start(std::nullopt, std::nullopt);
  auto s = test::make_link_samples(555);
  // Before any topology.
  ASSERT_TRUE(pub_->publish(s->snap.get()));
  ASSERT_TRUE(wait_total(1));
  EXPECT_EQ(rejected(RejectReason::kNoTopology), 1U);

  ASSERT_TRUE(pub_->publish(s->topology.get()));
  ASSERT_TRUE(eventually([&] { return rec_.sessions().size() == 1; }, 10.0));
  std::uint64_t sent = 2;
  // Each bad snapshot waits for its verdict (KEEP_LAST 1 would otherwise drop the older ones).
  const auto send_bad = [&](auto mutate, RejectReason reason) {
    auto bad = test::make_link_samples(555);
    mutate(bad->snap.get());
    ASSERT_TRUE(pub_->publish(bad->snap.get()));
    ++sent;
    ASSERT_TRUE(wait_total(sent));
    EXPECT_EQ(rejected(reason), 1U) << to_string(reason);
  };
  using M = proto::dds::MeshSnapshot;
  send_bad([](M& m) { m.protocol_version = 7; }, RejectReason::kVersion);
  send_bad([](M& m) { m.session_id = 556; }, RejectReason::kSession);
  send_bad([](M& m) { m.vertices._length -= 1; }, RejectReason::kSize);
  send_bad([](M& m) { m.uv_origin_m[0] = std::numeric_limits<double>::infinity(); },
           RejectReason::kNonFinite);
  send_bad([](M& m) { m.publish_time_ns = m.capture_time_ns - 5; }, RejectReason::kTimestamp);
  send_bad([](M& m) { m.uv_scale_m[1] = -1.0; }, RejectReason::kQuantization);
  send_bad([](M& m) { std::memset(m.vertices._buffer, 0, m.vertices._length); },
           RejectReason::kDegenerate);
  EXPECT_EQ(rec_.snapshots.load(), 0U) << "no bad snapshot reached the hook";

  // A good one, then its replay (same sequence): sequence backwards.
  ASSERT_TRUE(pub_->publish(s->snap.get()));
  ++sent;
  ASSERT_TRUE(eventually([&] { return rec_.snapshots.load() == 1; }, 10.0));
  ASSERT_TRUE(pub_->publish(s->snap.get()));
  ++sent;
  ASSERT_TRUE(wait_total(sent));
  EXPECT_EQ(rejected(RejectReason::kSequenceBackwards), 1U);

  // Bad topology and task.
  auto bt = test::make_link_samples(557);
  bt->topology->triangles._buffer[0] = 60000;
  ASSERT_TRUE(pub_->publish(bt->topology.get()));
  ++sent;
  ASSERT_TRUE(wait_total(sent));
  EXPECT_EQ(rejected(RejectReason::kIndexOutOfRange), 1U);
  s->task->segments._buffer[0].duration_s = -1.0;
  ASSERT_TRUE(pub_->publish(s->task.get()));
  ++sent;
  ASSERT_TRUE(wait_total(sent));
  EXPECT_EQ(rejected(RejectReason::kBadPath), 1U);
  EXPECT_EQ(rec_.tasks.load(), 0U);
  ASSERT_EQ(rec_.sessions().size(), 1U) << "the bad topology did not replace the good one";
  EXPECT_EQ(link_->counters().rejected_total(), 11U);

  // The counters reach the host in ControllerStatus.
  proto::dds::ControllerStatus st{};
  ASSERT_TRUE(eventually(
      [&] {
        return pub_->take_status(st) &&
               st.rejected[static_cast<std::size_t>(RejectReason::kBadPath)] == 1;
      },
      5.0));
  EXPECT_EQ(st.rejected[static_cast<std::size_t>(RejectReason::kDegenerate)], 1U);
  EXPECT_EQ(st.accepted_snapshots, 1U);
  EXPECT_EQ(st.mode, 1U) << "the controller's part came from fill_status";
}

TEST_F(LinkBadInput, WithAKeyOnlySignedFreshCommandsPass) {
  auth::Key key;
  key.size = 32;
  for (std::size_t i = 0; i < 32; ++i)
    key.bytes[i] = static_cast<std::uint8_t>(3 * i + 1);
  start(key, key);
  auto s = test::make_link_samples(808);
  ASSERT_TRUE(pub_->publish_topology(s->patch->topology));
  ASSERT_TRUE(eventually([&] { return rec_.sessions().size() == 1; }, 10.0));
  ASSERT_TRUE(pub_->publish_snapshot(*s->snapshot));
  ASSERT_TRUE(eventually([&] { return rec_.snapshots.load() == 1; }, 10.0));
  ASSERT_TRUE(pub_->publish(s->task.get()));  // signed with a fresh counter
  ASSERT_TRUE(eventually([&] { return rec_.tasks.load() == 1; }, 10.0));
  std::uint64_t seen = 3;
  // Replay of the exact task message (tag and counter as sent).
  ASSERT_TRUE(pub_->publish(s->task.get(), /*sign=*/false));
  ASSERT_TRUE(wait_total(++seen));
  EXPECT_EQ(rejected(RejectReason::kReplay), 1U);
  // An unsigned topology (an attacker without the key).
  auto evil = test::make_link_samples(666);
  ASSERT_TRUE(pub_->publish(evil->topology.get(), /*sign=*/false));
  ASSERT_TRUE(wait_total(++seen));
  EXPECT_EQ(rejected(RejectReason::kUnauthenticated), 1U);
  // A forged tag.
  evil->topology->auth.counter = auth::next_counter(0);
  evil->topology->auth.tag[0] = 1;
  ASSERT_TRUE(pub_->publish(evil->topology.get(), /*sign=*/false));
  ASSERT_TRUE(wait_total(++seen));
  EXPECT_EQ(rejected(RejectReason::kBadTag), 1U);
  EXPECT_EQ(rec_.sessions().size(), 1U);
  EXPECT_EQ(rec_.tasks.load(), 1U);
}

}  // namespace
}  // namespace imp::link

int main(int argc, char** argv) {
  imp::link::g_self = imp::test::self_path();
  if (argc >= 4 && std::strcmp(argv[1], "--host") == 0) {
    return imp::test::run_host(std::strtoull(argv[2], nullptr, 0), std::atoi(argv[3]),
                               argc >= 5 ? argv[4] : nullptr);
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
