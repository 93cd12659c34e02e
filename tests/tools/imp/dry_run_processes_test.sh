#!/usr/bin/env bash
# imp dry-run --processes: imp sim (camera frames over DDS, actuators on a CAN Unix socket),
# imp host --source dds --publish and imp-target as three processes in real time, 30 s. Checks
# that the loop closed across the processes: frames published and taken, snapshots used, the
# target tracking, never in FAULT, bounded errors, and, while the host runs (from the first tick
# after the topology to the first use of the host's last snapshot; after it the host has
# stopped, by design, and the target ages into STALE and HOLD):
#  - every tick's mode follows the age of the snapshot it used (TRACKING up to 0.15 s, STALE up
#    to 1 s, HOLD beyond): on at least 99 % of the ticks, whatever the machine's speed;
#  - TRACKING on at least 95 % of the ticks outside the outage of a split run: the steadiness of
#    the snapshot stream. Asserted when the host kept its latency (the target's capture → use
#    p99 under the 0.15 s at which a snapshot goes stale); on a machine too slow for that the
#    share is the host's speed, not the link's, and the test prints it instead (the latency
#    goals are figures of `imp latency` and `imp dry-run --processes`, docs/latency.md).
# Tick timing is compared with an idle loop measured in the same run (cyclictest at the same
# period and the same, normal, scheduling class): the target's ticks may be late only about as
# often as the machine delays an idle loop.
#
# Split when this machine allows it (root and `ip netns`; tests/tools/imp/split_link.sh): imp
# host in one network namespace, imp sim and imp-target in another, joined by a veth pair, each
# side's Cyclone configuration naming its veth and the other side as its only peer — camera
# frames, topology and snapshots all cross the link. The link then goes down for 2 s mid-run:
# from the target's telemetry (every tick), it must hold on to the host's last snapshot from
# before the outage, go STALE and then HOLD at that snapshot's configured ages (0.15 s, 1 s),
# never fault, use snapshots again within 3 s of the link coming back, and track again within
# those 3 s when the host keeps its latency (as above). Otherwise all three run here over the
# loopback-only configuration.
# usage: dry_run_processes_test.sh IMP SOURCE_DIR
set -u
IMP="$1" SRC="$2"
DIR="$(mktemp -d)"
ct_pid="" run_pid=""
ns_host="impph$$" ns_world="imppw$$"  # also the veth ends' names (at most 15 characters)
net=$((1 + $$ % 250))
ip_host="10.215.$net.1" ip_world="10.215.$net.2"
. "$SRC/tests/tools/imp/split_link.sh"
. "$SRC/tests/tools/imp/host_latency.sh"
cleanup() {
  kill $ct_pid $run_pid 2>/dev/null
  split_link_down "$ns_host" "$ns_world"
  [ -n "${KEEP_DIR:-}" ] && echo "kept $DIR" || rm -rf "$DIR"
}
trap cleanup EXIT
export CYCLONEDDS_URI="file://$SRC/protocol/dds/cyclonedds-loopback.xml"
export IMP_SOURCE_DIR="$SRC"
fail() { echo "FAIL: $*"; for f in sim host target; do echo "--- $f.out:"; tail -20 "$DIR/$f.out"; done; exit 1; }
monotonic() { python3 -c 'import time; print(time.monotonic_ns())'; }
SECONDS_RUN=30
DOWN_AT=16 DOWN_FOR=2  # the host's DDS source ends 3 s after its last frame: stay below that

split=0
run=("$IMP" dry-run --processes --seconds $SECONDS_RUN --out "$DIR" --quiet)
if split_link_up "$ns_host" "$ns_world" "$ip_host" "$ip_world"; then
  split=1
  cyclone_xml "$ns_host" "$ip_world" > "$DIR/host.xml"
  cyclone_xml "$ns_world" "$ip_host" > "$DIR/world.xml"
  run=(ip netns exec "$ns_world" env CYCLONEDDS_URI="file://$DIR/world.xml" "${run[@]}"
       --host-netns "$ns_host" --host-dds "$DIR/host.xml")
  echo "split: imp host in namespace $ns_host ($ip_host), imp sim and imp-target in $ns_world" \
       "($ip_world), over a veth pair; the link goes down at ${DOWN_AT} s for ${DOWN_FOR} s"
else
  echo "not split ($split_why_not): the three processes on this machine over loopback DDS"
fi

if command -v cyclictest >/dev/null; then
  cyclictest -q -t1 -p0 -i5000 -D$((SECONDS_RUN + 2)) -h20000 --histfile="$DIR/idle.hist" \
    > "$DIR/idle.log" 2>&1 &
  ct_pid=$!
fi
"${run[@]}" > "$DIR/stdout" 2>&1 &
run_pid=$!
t_down="" t_up=""
if [ "$split" -eq 1 ]; then
  # Each time read before its command: taking a veth down can take a good part of a second on
  # this VM, and the link is down somewhere after t_down.
  sleep $DOWN_AT
  t_down=$(monotonic)
  ip -n "$ns_host" link set "$ns_host" down || fail "could not bring the link down"
  sleep $DOWN_FOR
  t_up=$(monotonic)
  ip -n "$ns_host" link set "$ns_host" up || fail "could not bring the link up"
fi
wait "$run_pid"; rc=$?; run_pid=""
[ -n "$ct_pid" ] && { wait "$ct_pid"; ct_pid=""; }
cat "$DIR/stdout"
[ "$rc" -eq 0 ] || fail "imp dry-run --processes exited with $rc"
grep -q "exit codes: sim 0, target 0, host 0" "$DIR/stdout" || fail "a process failed"
published=$(sed -n 's/.*published \([0-9]*\) camera frames over DDS.*/\1/p' "$DIR/sim.out")
[ "${published:-0}" -ge $((SECONDS_RUN * 20)) ] || fail "imp sim published only ${published:-0} frames"
# At least 5 frames a second: the camera stream reached the host. How many more it takes is its
# speed on this machine (about 10 a second on a slow shared VM, up to the camera's 30).
taken=$(sed -n 's/.*camera over DDS: \([0-9]*\) frames taken.*/\1/p' "$DIR/host.out")
[ "${taken:-0}" -ge $((SECONDS_RUN * 5)) ] || fail "imp host took only ${taken:-0} frames"
grep -q "accepted 1 topologies" "$DIR/target.out" || fail "the target got no topology"
modes=$(grep "  modes:" "$DIR/target.out")
count() { sed -n "s/.* $1=\([0-9]*\).*/\1/p" <<<"$modes"; }
[ "$(count FAULT)" -eq 0 ] || fail "ticks in FAULT"
# Enough TRACKING ticks for the error bounds below to mean something: 1000 (5 s of the 30).
evaluated=$(sed -n 's/.*"evaluated_ticks": \([0-9]*\).*/\1/p' "$DIR/results.json")
[ "${evaluated:-0}" -ge 1000 ] || fail "only ${evaluated:-0} evaluated ticks"
r_imp=$(sed -n 's/^| r IMP \[cm\] | \([0-9.]*\) .*/\1/p' "$DIR/summary.md")
awk -v r="${r_imp:-99}" 'BEGIN { exit !(r < 0.3) }' || fail "IMP r RMSE ${r_imp:-?} cm (bound 0.3)"
r_robot=$(sed -n 's/^| r Robot \[cm\] | \([0-9.]*\) .*/\1/p' "$DIR/summary.md")
awk -v r="${r_robot:-99}" 'BEGIN { exit !(r < 0.5) }' || fail "Robot r RMSE ${r_robot:-?} cm (bound 0.5)"

# Late ticks (wake-up > one period) against the idle loop's late wake-ups in the same run.
timing=$(python3 - "$DIR/telemetry.csv" "$DIR/idle.hist" <<'PY'
import csv, sys
wake = [int(r["wake_latency_ns"]) for r in csv.DictReader(open(sys.argv[1])) if int(r["wake_latency_ns"]) >= 0]
late = sum(1 for w in wake if w > 5_000_000)
idle_n = idle_late = 0
try:
    for line in open(sys.argv[2]):
        if line.startswith("#") or not line.strip():
            continue
        us, n = line.split()[:2]
        idle_n += int(n)
        if int(us) > 5000:
            idle_late += int(n)
    for line in open(sys.argv[2]):
        if line.startswith("# Histogram Overflows:"):
            idle_late += int(line.split(":")[1].split()[0])
except OSError:
    idle_n = 0
wake.sort()
p99 = wake[int(0.99 * (len(wake) - 1))] / 1e3 if wake else 0
print(len(wake), late, f"{p99:.0f}", idle_n, idle_late)
PY
)
read -r ticks late p99_us idle_n idle_late <<<"$timing"
echo "tick timing: $late of $ticks ticks woke more than a period late (wake-up p99 $p99_us us);" \
     "idle loop in the same run: $idle_late of $idle_n"
if [ "${idle_n:-0}" -gt 0 ]; then
  # As often as the idle loop, allowing for the target's 3 busy neighbours: 1 % of the ticks
  # more, plus 3 × the idle loop's rate.
  awk -v l="$late" -v t="$ticks" -v il="$idle_late" -v in_="$idle_n" \
    'BEGIN { exit !(l / t <= 0.01 + 3 * il / in_) }' ||
    fail "$late of $ticks ticks late against $idle_late of $idle_n for the idle loop"
else
  echo "cyclictest not available: tick timing not compared"
fi
# The ticks while the host runs (see the top), from the target's telemetry. Prints the share of
# them whose mode follows their snapshot's age, then the TRACKING share with, for a DOWN time
# (split run), the outage from it to the first TRACKING tick after the HOLD it causes left out,
# and that window's tick count; "none none 0" when there is no window.
tracking_share() {
  python3 - "$DIR/telemetry.csv" "$@" <<'PY'
import csv, sys
STALE_S, HOLD_S = 0.15, 1.0  # the controller's default ages (docs/configuration.md)
rows = list(csv.DictReader(open(sys.argv[1])))
ticks = [(int(r["t_ns"]) / 1e9, r["mode"], int(r["snapshot_sequence"]),
          int(r["snapshot_age_ns"]) / 1e9) for r in rows]
started = next((t for t, m, _, _ in ticks if m != "WAIT_TOPOLOGY"), None)
last = max((q for _, _, q, _ in ticks), default=0)
ended = next((t for t, _, q, _ in ticks if q == last and last > 0), None)
if started is None or ended is None:
    print("none none 0"); sys.exit()
def mode_for(age):
    return "TRACKING" if age <= STALE_S else "STALE" if age <= HOLD_S else "HOLD"
running = [(t, m, a) for t, m, _, a in ticks if started <= t < ended]
agree = sum(1 for _, m, a in running if m == mode_for(a)) / len(running)
skip = (0.0, 0.0)
if len(sys.argv) > 2:
    down = int(sys.argv[2]) / 1e9
    hold = next((i for i, (t, m, _, _) in enumerate(ticks) if t >= down and m == "HOLD"), None)
    back = (next((t for t, m, _, _ in ticks[hold:] if m == "TRACKING"), None)
            if hold is not None else None)
    skip = (down, back if back is not None else float("inf"))
window = [m for t, m, _ in running if not (skip[0] <= t < skip[1])]
n = len(window)
share = f"{sum(1 for m in window if m == 'TRACKING') / n:.3f}" if n else "none"
print(f"{agree:.4f} {share} {n}")
PY
}
read -r agree share share_ticks <<<"$(tracking_share ${t_down:+"$t_down"})"
awk -v a="$agree" 'BEGIN { exit !(a != "none" && a >= 0.99) }' ||
  fail "the mode followed the snapshot age on only $agree of the ticks while the host ran (bound 0.99)"
echo "modes while the host ran: $agree of the ticks in the mode their snapshot's age calls for"
use_p99=$(capture_to_use_p99 "$DIR/target.out")
window_name="TRACKING share while the host ran$([ "$split" -eq 1 ] && echo ", outside the outage")"
if kept_stale_latency "$use_p99"; then
  awk -v s="$share" 'BEGIN { exit !(s != "none" && s >= 0.95) }' ||
    fail "$window_name: $share of $share_ticks ticks (goal 0.95; capture→use p99 $use_p99 ms)"
  echo "$window_name: $share of $share_ticks ticks (goal 0.95; capture→use p99 $use_p99 ms)"
else
  echo "$window_name: $share of $share_ticks ticks, not held to the 0.95 goal: this machine's" \
       "host delivered its snapshots with a capture→use p99 of ${use_p99:-?} ms, beyond the 150 ms" \
       "at which a snapshot goes stale (its stage table is in host.out)"
fi
outage=""
if [ "$split" -eq 1 ]; then
  # The outage on the target's own clock: its telemetry stamps every tick on CLOCK_MONOTONIC,
  # the clock t_down and t_up were read on, and gives each tick's snapshot and its age. The
  # snapshot in use at the first HOLD after the link went down, its age then and when it first
  # went STALE (or at its first tick, when it arrived already stale), how much later than t_down
  # it was captured, and, after the link came back: the first use of a snapshot captured after
  # it and the first TRACKING tick (s after t_up).
  outage=$(python3 - "$DIR/telemetry.csv" "$t_down" "$t_up" <<'PY'
import csv, sys
down, up = (int(a) / 1e9 for a in sys.argv[2:4])
ticks = [(int(r["t_ns"]) / 1e9, r["mode"], int(r["snapshot_sequence"]),
          int(r["snapshot_age_ns"]) / 1e9) for r in csv.DictReader(open(sys.argv[1]))]
hold = next((i for i, (t, m, _, _) in enumerate(ticks) if t >= down and m == "HOLD"), None)
if hold is None:
    print("none"); sys.exit()
t_hold, _, seq, hold_age = ticks[hold]
same = [(t, m, a) for t, m, q, a in ticks if q == seq]
first_stale = next((a for _, m, a in same if m == "STALE"), None)
arrived_stale = "yes" if same[0][1] != "TRACKING" else "no"
captured_after_down = t_hold - hold_age - down
fresh = next((t for t, _, q, a in ticks[hold:] if t - a > up), None)
back = next((t for t, m, _, _ in ticks[hold:] if m == "TRACKING"), None)
fmt = lambda x: "none" if x is None else f"{x:.3f}"
print(f"{hold_age:.3f} {fmt(first_stale)} {arrived_stale} {captured_after_down:.3f}",
      fmt(None if fresh is None else fresh - up), fmt(None if back is None else back - up))
PY
)
  read -r hold_age stale_age arrived_stale captured_after fresh_after back_after <<<"$outage"
  [ "$hold_age" != none ] || fail "link down: no HOLD after it"
  [ "$fresh_after" != none ] && [ "$back_after" != none ] ||
    fail "link up: no snapshot from after it, or no TRACKING again ($outage)"
  # The snapshot the target held on was the host's last before the outage (captured before the
  # link went down, or while the command took it down: under 0.5 s); HOLD at its age of 1 s, to
  # a tick either side plus 25 ms for a tick that the loaded machine wakes late (this loop is not
  # real-time), and STALE at 0.15 s to the same, unless it arrived older than that; snapshots
  # again within 3 s of the link coming back.
  awk -v h="$hold_age" -v s="$stale_age" -v late="$arrived_stale" -v c="$captured_after" \
      -v f="$fresh_after" 'BEGIN {
    if (h < 0.995 || h > 1.035) exit 1
    if (late == "no" && (s == "none" || s < 0.145 || s > 0.185)) exit 1
    if (late == "yes" && s != "none" && s < 0.15) exit 1
    if (c > 0.5) exit 1
    if (f < 0 || f > 3.0) exit 1 }' ||
    fail "link down: HOLD at the snapshot age $hold_age s (expected 1 s), STALE at $stale_age s (expected 0.15 s; it arrived stale: $arrived_stale), that snapshot captured $captured_after s after the link went down (expected < 0.5); link up: a new snapshot after $fresh_after s (expected < 3)"
  # TRACKING again within 3 s when the host keeps its latency (see the TRACKING share above).
  if kept_stale_latency "$use_p99"; then
    awk -v b="$back_after" 'BEGIN { exit !(b >= -0.05 && b <= 3.0) }' ||
      fail "link up: TRACKING again only $back_after s after it (expected < 3 s)"
    back_note="TRACKING again $back_after s after it"
  else
    back_note="TRACKING again $back_after s after it (not held to 3 s: capture→use p99 $use_p99 ms)"
  fi
  echo "link down: HOLD at the snapshot age $hold_age s, STALE at $stale_age s (arrived stale:" \
       "$arrived_stale); link up: a new snapshot after $fresh_after s, $back_note; no FAULT"
  outage=", link outage survived"
fi
echo "PASS$([ "$split" -eq 1 ] && echo " (split over veth)"): $published frames published," \
     "$taken taken by the host, TRACKING $share while the host ran, $evaluated ticks evaluated," \
     "IMP r RMSE $r_imp cm, Robot $r_robot cm$outage"
