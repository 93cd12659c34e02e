#!/usr/bin/env bash
# imp dry-run --processes: imp sim (camera frames over DDS, actuators on a CAN Unix socket),
# imp host --source dds --publish and imp-target as three processes in real time over the
# loopback-only Cyclone configuration, 30 s. Checks that the loop closed across the processes:
# frames published and taken, snapshots used, the target tracking, never in FAULT, bounded
# errors. The share of TRACKING ticks after start-up is printed, not asserted: it follows the
# host's frame rate, a timing figure that a shared machine's load moves (goal: 95 %). Tick
# timing is compared with an idle loop measured in the same run (cyclictest at the same period
# and the same, normal, scheduling class): the target's ticks may be late only about as often
# as the machine delays an idle loop.
# usage: dry_run_processes_test.sh IMP SOURCE_DIR
set -u
IMP="$1" SRC="$2"
DIR="$(mktemp -d)"
ct_pid=""
trap 'kill $ct_pid 2>/dev/null; rm -rf "$DIR"' EXIT
export CYCLONEDDS_URI="file://$SRC/protocol/dds/cyclonedds-loopback.xml"
export IMP_SOURCE_DIR="$SRC"
fail() { echo "FAIL: $*"; for f in sim host target; do echo "--- $f.out:"; tail -20 "$DIR/$f.out"; done; exit 1; }
SECONDS_RUN=30

if command -v cyclictest >/dev/null; then
  cyclictest -q -t1 -p0 -i5000 -D$((SECONDS_RUN + 2)) -h20000 --histfile="$DIR/idle.hist" \
    > "$DIR/idle.log" 2>&1 &
  ct_pid=$!
fi
"$IMP" dry-run --processes --seconds $SECONDS_RUN --out "$DIR" --quiet > "$DIR/stdout" 2>&1
rc=$?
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
after_start=$(( $(count TRACKING) + $(count STALE) + $(count HOLD) ))
share=$(awk -v t="$(count TRACKING)" -v n="$after_start" 'BEGIN { printf "%.3f", n ? t / n : 0 }')
echo "TRACKING share after start-up: $share (goal 0.95; printed, not asserted)"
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
echo "PASS: $published frames published, $taken taken by the host, TRACKING $share after" \
     "start-up, $evaluated ticks evaluated, IMP r RMSE $r_imp cm, Robot $r_robot cm"
