#!/usr/bin/env bash
# imp host → imp-target over DDS on one machine (the loopback-only Cyclone configuration), with
# a host killed mid-run. The host pipeline runs on the simulator in real time and publishes
# topology and snapshots; the target takes them through its link thread and tracks them at
# 200 Hz against its loopback actuators. After ~10 s the host gets kill -9: the target must go
# STALE, then HOLD, at the configured snapshot ages (0.15 s, 1 s), never fault, and return to
# TRACKING when a second host starts a new session (a second topology, accepted without
# restarting the target). It prints the capture → first-use latency of the snapshots it used.
# usage: host_to_target_dds_test.sh IMP IMP_TARGET SOURCE_DIR
set -u
IMP="$1" TARGET="$2" SRC="$3"
DIR="$(mktemp -d)"
target_pid="" host_pid=""
trap 'kill $target_pid $host_pid 2>/dev/null; rm -rf "$DIR"' EXIT
fail() { echo "FAIL: $*"; echo "--- imp-target:"; cat "$DIR/target.out"; echo "--- imp host 1:";
         cat "$DIR/host1.out"; echo "--- imp host 2:"; cat "$DIR/host2.out" 2>/dev/null; exit 1; }
now() { date +%s.%N; }
export CYCLONEDDS_URI="file://$SRC/protocol/dds/cyclonedds-loopback.xml"
# The host command (an array, not a function: $! must be imp's own pid for the kill).
host=("$IMP" host --source "sim:$SRC/tools/scenarios/default.toml"
      --config "$SRC/tools/dryrun/pipeline.toml" --publish --quiet)

cat > "$DIR/target.toml" <<TOML
seconds = 26.0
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
"$TARGET" --config "$DIR/target.toml" > "$DIR/target.out" 2>&1 &
target_pid=$!
"${host[@]}" --seconds 60 > "$DIR/host1.out" 2>&1 &
host_pid=$!
sleep 11
kill -9 "$host_pid"; t_kill=$(now); wait "$host_pid" 2>/dev/null; host_pid=""
sleep 4
"${host[@]}" --seconds 8 > "$DIR/host2.out" 2>&1 || fail "the second imp host exited with $?"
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
used=$(sed -n 's/.*capture→use *n=\([0-9]*\).*/\1/p' "$DIR/target.out")
[ "${used:-0}" -ge 300 ] || fail "only ${used:-0} snapshots used"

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
echo "PASS: $used snapshots used, $(count TRACKING) ticks in TRACKING, no fault"
