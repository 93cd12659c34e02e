#!/usr/bin/env bash
# imp host → imp-target over DDS, with a host killed mid-run and, when split, a link brought down.
#
# Split when this machine allows it (root and `ip netns`): imp host in one network namespace and
# imp-target in another, joined by a veth pair, each side with a Cyclone configuration that names
# its veth interface and the other side as its only unicast peer (no multicast, no loopback): the
# PC–board deployment in miniature. Otherwise both run here over the loopback-only configuration,
# and the test says so.
#
# The host pipeline runs on the simulator in real time and publishes topology and snapshots; the
# target takes them through its link thread and tracks them at 200 Hz against its loopback
# actuators. Timeline on the target's clock:
#   0 s   host 1 starts;
#   11 s  host 1 gets kill -9: the target must go STALE, then HOLD, at the configured snapshot
#         ages (0.15 s, 1 s), and never fault;
#   15 s  host 2 starts (a new session): a second topology, accepted without restarting the
#         target, and TRACKING again;
#   19 s  split only: the link goes down for 3 s: STALE and HOLD again at the same ages, then
#         TRACKING again when it comes back (within 3 s when the host keeps a capture → use
#         p99 under the 0.15 s at which snapshots go stale), in the same session (no third
#         topology).
# It prints the capture → first-use latency of the snapshots the target used.
# usage: host_to_target_dds_test.sh IMP IMP_TARGET SOURCE_DIR
set -u
IMP="$1" TARGET="$2" SRC="$3"
DIR="$(mktemp -d)"
target_pid="" host_pid=""
ns_host="imph$$" ns_target="impt$$"  # also the veth ends' names (at most 15 characters)
net=$((1 + $$ % 250))
ip_host="10.214.$net.1" ip_target="10.214.$net.2"
. "$SRC/tests/tools/imp/split_link.sh"
. "$SRC/tests/tools/imp/host_latency.sh"
cleanup() {
  kill $target_pid $host_pid 2>/dev/null
  split_link_down "$ns_host" "$ns_target"
  rm -rf "$DIR"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; echo "--- imp-target:"; cat "$DIR/target.out"; echo "--- imp host 1:";
         cat "$DIR/host1.out"; echo "--- imp host 2:"; cat "$DIR/host2.out" 2>/dev/null; exit 1; }
now() { date +%s.%N; }
export CYCLONEDDS_URI="file://$SRC/protocol/dds/cyclonedds-loopback.xml"

split=0 why_not=""
if split_link_up "$ns_host" "$ns_target" "$ip_host" "$ip_target"; then
  split=1
else
  why_not="$split_why_not"
fi
if [ "$split" -eq 1 ]; then
  cyclone_xml "$ns_host" "$ip_target" > "$DIR/host.xml"
  cyclone_xml "$ns_target" "$ip_host" > "$DIR/target.xml"
  # ip netns exec and env exec the command: $! stays imp's own pid, for the kill.
  on_host=(ip netns exec "$ns_host" env CYCLONEDDS_URI="file://$DIR/host.xml")
  on_target=(ip netns exec "$ns_target" env CYCLONEDDS_URI="file://$DIR/target.xml")
  echo "split: imp host in namespace $ns_host ($ip_host), imp-target in $ns_target" \
       "($ip_target), over a veth pair"
  target_seconds=30 host2_seconds=12
else
  on_host=(env) on_target=(env)
  echo "not split ($why_not): imp host and imp-target on this machine over loopback DDS"
  target_seconds=26 host2_seconds=8
fi
# The host command (an array, not a function: $! must be imp's own pid for the kill).
host=("${on_host[@]}" "$IMP" host --source "sim:$SRC/tools/scenarios/default.toml"
      --config "$SRC/tools/dryrun/pipeline.toml" --publish --quiet)

cat > "$DIR/target.toml" <<TOML
seconds = $target_seconds
status_period = 0.1
[input]
source = "dds"
[link]
max_clock_offset = 0.5
# The loopback actuators are a normal-priority thread on a shared machine: their replies can be
# later than a real bus's (default 0.05 s). The test is about the link, not the bus.
[controller.safety]
can_timeout = 0.25
TOML
t0=$(now)
"${on_target[@]}" "$TARGET" --config "$DIR/target.toml" > "$DIR/target.out" 2>&1 &
target_pid=$!
"${host[@]}" --seconds 60 > "$DIR/host1.out" 2>&1 &
host_pid=$!
sleep 11
kill -9 "$host_pid"; t_kill=$(now); wait "$host_pid" 2>/dev/null; host_pid=""
sleep 4
"${host[@]}" --seconds $host2_seconds > "$DIR/host2.out" 2>&1 &
host_pid=$!
if [ "$split" -eq 1 ]; then
  sleep 4
  ip -n "$ns_host" link set "$ns_host" down || fail "could not bring the link down"
  t_down=$(now)
  sleep 3
  ip -n "$ns_host" link set "$ns_host" up || fail "could not bring the link up"
  t_up=$(now)
fi
wait "$host_pid"; rc=$?; host_pid=""
[ "$rc" -eq 0 ] || fail "the second imp host exited with $rc"
wait "$target_pid"; rc=$?; target_pid=""
[ "$rc" -eq 0 ] || fail "imp-target exited with $rc"
grep -v "^t=" "$DIR/target.out"

grep -q "input: dds" "$DIR/target.out" || fail "imp-target did not use the DDS input"
grep -q "accepted 2 topologies" "$DIR/target.out" ||
  fail "expected two topologies (one per host session)"
# Only snapshots that overtook the reliable topology at start-up may be rejected (DDS orders
# samples within a topic, not across topics).
grep -qE "rejected (0|[0-9]+ \(no topology [0-9]+\))$" "$DIR/target.out" ||
  fail "samples were rejected"
grep -q "fault none" "$DIR/target.out" || fail "the controller faulted"
modes=$(grep "  modes:" "$DIR/target.out")
count() { sed -n "s/.* $1=\([0-9]*\).*/\1/p" <<<"$modes"; }
[ "$(count FAULT)" -eq 0 ] || fail "ticks in FAULT"
[ "$(count TRACKING)" -ge 2000 ] || fail "only $(count TRACKING) ticks in TRACKING"
[ "$(count STALE)" -gt 0 ] && [ "$(count HOLD)" -gt 0 ] || fail "no STALE or HOLD after the kill"
# The hosts publish for about 18 s of the run (split: 10 s before the kill, 11 s after the
# restart less the 3 s outage); at least 150 snapshots used is 8 a second. How many more is the
# host's speed on this machine: 16 a second on a slow shared VM, up to the camera's 30.
used=$(sed -n 's/.*capture→use *n=\([0-9]*\).*/\1/p' "$DIR/target.out")
[ "${used:-0}" -ge 150 ] || fail "only ${used:-0} snapshots used"

# The transitions on the target's own clock (status lines every 0.1 s, "t=  12.3 s  MODE"),
# against the kill time on this script's clock (the target started within ~0.1 s of t0).
kill_s=$(echo "$t_kill - $t0" | bc)
first_after() {  # first_after MODE SECONDS: time of the first status line in MODE after SECONDS
  awk -v m="$1" -v t="$2" '$1 == "t=" && $2 + 0 > t && $4 == m { print $2; exit }' \
    "$DIR/target.out"
}
stale=$(first_after STALE "$kill_s"); hold=$(first_after HOLD "$kill_s")
back=$(first_after TRACKING "${hold:-1e9}")
[ -n "$stale" ] && [ -n "$hold" ] && [ -n "$back" ] ||
  fail "transitions after the kill at $kill_s s: STALE ${stale:-none}, HOLD ${hold:-none}, TRACKING ${back:-none}"
awk -v k="$kill_s" -v s="$stale" -v h="$hold" 'BEGIN {
  # STALE 0.15 s after the last snapshot: shortly after the kill (give or take a frame, a status
  # period and the start-up offset of the target from t0). HOLD 1 s after it, so 0.85 s after STALE
  # (give or take a status period) whatever the offset.
  if (s - k < -0.4 || s - k > 0.6) exit 1
  if (h - s < 0.65 || h - s > 1.05) exit 1 }' ||
  fail "kill at $kill_s s: STALE at $stale s, HOLD at $hold s (expected STALE within -0.4..+0.6 s of the kill, HOLD 0.65..1.05 s after STALE)"
echo "kill -9 at $kill_s s: STALE at $stale s, HOLD at $hold s, TRACKING again at $back s"
if [ "$split" -eq 1 ]; then
  down_s=$(echo "$t_down - $t0" | bc); up_s=$(echo "$t_up - $t0" | bc)
  stale2=$(first_after STALE "$down_s"); hold2=$(first_after HOLD "$down_s")
  back2=$(first_after TRACKING "${hold2:-1e9}")
  [ -n "$stale2" ] && [ -n "$hold2" ] && [ -n "$back2" ] ||
    fail "transitions after the link went down at $down_s s: STALE ${stale2:-none}, HOLD ${hold2:-none}, TRACKING ${back2:-none}"
  # TRACKING again within 3 s of the link coming back needs a snapshot younger than 0.15 s at
  # its first tick: held to it when the host keeps that latency (capture→use p99 under 150 ms);
  # on a machine too slow for that, the first young snapshot is the host's speed, not the link's.
  use_p99=$(capture_to_use_p99 "$DIR/target.out")
  max_back=3.0 back_note="" back_goal="TRACKING within 3 s of the link coming back"
  if ! kept_stale_latency "$use_p99"; then
    max_back=1e9 back_note=" (not held to 3 s: capture→use p99 ${use_p99:-?} ms)"
    back_goal="TRACKING again after the link came back$back_note"
  fi
  awk -v d="$down_s" -v u="$up_s" -v s="$stale2" -v h="$hold2" -v b="$back2" -v mb="$max_back" 'BEGIN {
    # As for the kill; and TRACKING again after the link came back.
    if (s - d < -0.4 || s - d > 0.6) exit 1
    if (h - s < 0.65 || h - s > 1.05) exit 1
    if (b < u - 0.2 || b - u > mb) exit 1 }' ||
    fail "link down at $down_s s, up at $up_s s: STALE at $stale2 s, HOLD at $hold2 s, TRACKING at $back2 s (expected as for the kill, and $back_goal)"
  echo "link down at $down_s s: STALE at $stale2 s, HOLD at $hold2 s; up at $up_s s: TRACKING" \
       "again at $back2 s$back_note"
fi
echo "PASS ($([ "$split" -eq 1 ] && echo "split over veth" || echo "loopback")): $used snapshots used, $(count TRACKING) ticks in TRACKING, no fault"
