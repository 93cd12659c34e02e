#!/usr/bin/env bash
# imp dry-run --processes: imp sim (camera frames over DDS, actuators on a CAN Unix socket),
# imp host --source dds --publish and imp-target as three processes in real time, 30 s. Checks
# that the loop closed across the processes: frames published and taken, snapshots used, the
# target tracking, never in FAULT, bounded errors, and in TRACKING for at least 95 % of the
# ticks while the host runs: from the first tick after the topology to the first use of the
# host's last snapshot (after it the host has stopped, by design, and the target ages into STALE
# and HOLD), outside the outage of a split run. Tick timing is compared with an idle loop
# measured in the same run (cyclictest at the same period and the same, normal, scheduling
# class): the target's ticks may be late only about as often as the machine delays an idle loop.
#
# Split when this machine allows it (root and `ip netns`; tests/tools/imp/split_link.sh): imp
# host in one network namespace, imp sim and imp-target in another, joined by a veth pair, each
# side's Cyclone configuration naming its veth and the other side as its only peer — camera
# frames, topology and snapshots all cross the link. The link then goes down for 2 s mid-run:
# from the target's telemetry (every tick), it must go STALE and then HOLD at the configured
# snapshot ages (0.15 s, 1 s: 0.85 s apart), never fault, and track again within 3 s of the link
# coming back. Otherwise all three run here over the loopback-only configuration.
# usage: dry_run_processes_test.sh IMP SOURCE_DIR
set -u
IMP="$1" SRC="$2"
DIR="$(mktemp -d)"
ct_pid="" run_pid=""
ns_host="impph$$" ns_world="imppw$$"  # also the veth ends' names (at most 15 characters)
net=$((1 + $$ % 250))
ip_host="10.215.$net.1" ip_world="10.215.$net.2"
. "$SRC/tests/tools/imp/split_link.sh"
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
  # Each time read before and after the command: taking a veth down can take a good part of a
  # second on this VM, and the link is down somewhere in between.
  sleep $DOWN_AT
  t_down=$(monotonic)
  ip -n "$ns_host" link set "$ns_host" down || fail "could not bring the link down"
  t_down_done=$(monotonic)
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
taken=$(sed -n 's/.*camera over DDS: \([0-9]*\) frames taken.*/\1/p' "$DIR/host.out")
[ "${taken:-0}" -ge $((SECONDS_RUN * 10)) ] || fail "imp host took only ${taken:-0} frames"
grep -q "accepted 1 topologies" "$DIR/target.out" || fail "the target got no topology"
modes=$(grep "  modes:" "$DIR/target.out")
count() { sed -n "s/.* $1=\([0-9]*\).*/\1/p" <<<"$modes"; }
[ "$(count FAULT)" -eq 0 ] || fail "ticks in FAULT"
evaluated=$(sed -n 's/.*"evaluated_ticks": \([0-9]*\).*/\1/p' "$DIR/results.json")
[ "${evaluated:-0}" -ge $((SECONDS_RUN * 50)) ] || fail "only ${evaluated:-0} evaluated ticks"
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
# The TRACKING share while the host runs (see the top), from the target's telemetry; with a
# DOWN time (split run), the outage from it to the first TRACKING tick after the HOLD it causes
# is left out. Prints "share ticks" or "none 0" when there is no window.
tracking_share() {
  python3 - "$DIR/telemetry.csv" "$@" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
ticks = [(int(r["t_ns"]) / 1e9, r["mode"], int(r["snapshot_sequence"])) for r in rows]
started = next((t for t, m, _ in ticks if m != "WAIT_TOPOLOGY"), None)
last = max((q for _, _, q in ticks), default=0)
ended = next((t for t, _, q in ticks if q == last and last > 0), None)
skip = (0.0, 0.0)
if len(sys.argv) > 2:
    down = int(sys.argv[2]) / 1e9
    hold = next((i for i, (t, m, _) in enumerate(ticks) if t >= down and m == "HOLD"), None)
    back = (next((t for t, m, _ in ticks[hold:] if m == "TRACKING"), None)
            if hold is not None else None)
    skip = (down, back if back is not None else float("inf"))
if started is None or ended is None:
    print("none 0"); sys.exit()
window = [m for t, m, _ in ticks if started <= t < ended and not (skip[0] <= t < skip[1])]
n = len(window)
print(f"{sum(1 for m in window if m == 'TRACKING') / n:.3f} {n}" if n else "none 0")
PY
}
read -r share share_ticks <<<"$(tracking_share ${t_down:+"$t_down"})"
awk -v s="$share" 'BEGIN { exit !(s != "none" && s >= 0.95) }' ||
  fail "TRACKING share while the host ran: $share of $share_ticks ticks (goal 0.95)"
echo "TRACKING share while the host ran$([ "$split" -eq 1 ] && echo ", outside the outage"):" \
     "$share of $share_ticks ticks (goal 0.95)"
outage=""
if [ "$split" -eq 1 ]; then
  # The outage on the target's own clock: its telemetry stamps every tick on CLOCK_MONOTONIC,
  # the clock t_down and t_up were read on.
  outage=$(python3 - "$DIR/telemetry.csv" "$t_down" "$t_down_done" "$t_up" <<'PY'
import csv, sys
down, done, up = (int(a) / 1e9 for a in sys.argv[2:5])
ticks = [(int(r["t_ns"]) / 1e9, r["mode"]) for r in csv.DictReader(open(sys.argv[1]))]
hold = next((i for i, (t, m) in enumerate(ticks) if t >= down and m == "HOLD"), None)
if hold is None:
    print("none none none"); sys.exit()
stale = hold  # the STALE run that led into HOLD, back to its first tick
while stale > 0 and ticks[stale - 1][1] == "STALE":
    stale -= 1
back = next((t for t, m in ticks[hold:] if m == "TRACKING"), None)
print(f"{ticks[stale][0] - down:.3f} {ticks[hold][0] - ticks[stale][0]:.3f}",
      "none" if back is None else f"{back - up:.3f}", f"{done - down:.3f}")
PY
)
  read -r stale_after hold_after_stale back_after down_took <<<"$outage"
  [ "$stale_after" != none ] && [ "$back_after" != none ] ||
    fail "link down: no HOLD after it, or no TRACKING after the link came back ($outage)"
  awk -v s="$stale_after" -v h="$hold_after_stale" -v b="$back_after" -v d="$down_took" 'BEGIN {
    # STALE when the last snapshot is 0.15 s old: the last one before the link went down was
    # captured up to ~0.15 s earlier (capture→use latency and a frame period), and a late
    # snapshot may have put the target in STALE just before. HOLD when that same snapshot is
    # 1 s old: 0.85 s after STALE, to a tick (5 ms) either side, plus up to 25 ms for a tick
    # that the loaded machine wakes late (this loop is not real-time). TRACKING within 3 s of
    # the link coming back.
    if (s < -0.3 || s > 0.4 + d) exit 1
    if (h < 0.82 || h > 0.88) exit 1
    if (b < -0.05 || b > 3.0) exit 1 }' ||
    fail "link down: STALE ${stale_after} s after it, HOLD ${hold_after_stale} s after STALE, TRACKING ${back_after} s after the link came back (expected -0.3..0.4 + the ${down_took} s the command took, 0.82..0.88, 0..3)"
  echo "link down (the command took ${down_took} s): STALE ${stale_after} s after it, HOLD" \
       "${hold_after_stale} s after STALE;" \
       "link up: TRACKING again ${back_after} s after it; no FAULT"
  outage=", link outage survived"
fi
echo "PASS$([ "$split" -eq 1 ] && echo " (split over veth)"): $published frames published," \
     "$taken taken by the host, TRACKING $share while the host ran, $evaluated ticks evaluated," \
     "IMP r RMSE $r_imp cm, Robot $r_robot cm$outage"
