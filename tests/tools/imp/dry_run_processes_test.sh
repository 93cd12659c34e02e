#!/usr/bin/env bash
# imp dry-run --processes: imp sim (camera frames over DDS, actuators on a CAN Unix socket),
# imp host --source dds --publish and imp-target as three processes in real time over the
# loopback-only Cyclone configuration, 10 s. Checks that the loop closed across the processes
# (frames published and taken, snapshots used by the target, TRACKING ticks evaluated) and loose
# bounds on the errors; the timing-dependent figures are printed, not asserted (a shared CI
# machine can starve a real-time run).
# usage: dry_run_processes_test.sh IMP SOURCE_DIR
set -u
IMP="$1" SRC="$2"
DIR="$(mktemp -d)"
trap 'rm -rf "$DIR"' EXIT
export CYCLONEDDS_URI="file://$SRC/protocol/dds/cyclonedds-loopback.xml"
export IMP_SOURCE_DIR="$SRC"
fail() { echo "FAIL: $*"; for f in sim host target; do echo "--- $f.out:"; tail -20 "$DIR/$f.out"; done; exit 1; }

"$IMP" dry-run --processes --seconds 10 --out "$DIR" --quiet > "$DIR/stdout" 2>&1
rc=$?
cat "$DIR/stdout"
[ "$rc" -eq 0 ] || fail "imp dry-run --processes exited with $rc"
grep -q "exit codes: sim 0, target 0, host 0" "$DIR/stdout" || fail "a process failed"
published=$(sed -n 's/.*published \([0-9]*\) camera frames over DDS.*/\1/p' "$DIR/sim.out")
[ "${published:-0}" -ge 100 ] || fail "imp sim published only ${published:-0} frames in 10 s"
taken=$(sed -n 's/.*camera over DDS: \([0-9]*\) frames taken.*/\1/p' "$DIR/host.out")
[ "${taken:-0}" -ge 30 ] || fail "imp host took only ${taken:-0} frames"
grep -q "accepted 1 topologies" "$DIR/target.out" || fail "the target got no topology"
used=$(sed -n 's/.*capture→use *n=\([0-9]*\).*/\1/p' "$DIR/target.out")
[ "${used:-0}" -ge 30 ] || fail "the target used only ${used:-0} snapshots"
evaluated=$(sed -n 's/.*"evaluated_ticks": \([0-9]*\).*/\1/p' "$DIR/results.json")
[ "${evaluated:-0}" -ge 50 ] || fail "only ${evaluated:-0} evaluated ticks"
# IMP r RMSE in cm (the row "| r IMP [cm] | 0.148 [0.3] | ...").
r_imp=$(sed -n 's/^| r IMP \[cm\] | \([0-9.]*\) .*/\1/p' "$DIR/summary.md")
awk -v r="${r_imp:-99}" 'BEGIN { exit !(r < 0.5) }' || fail "IMP r RMSE ${r_imp:-?} cm (bound 0.5)"
echo "PASS: $published frames published, $taken taken by the host, $used snapshots used," \
     "$evaluated ticks evaluated, IMP r RMSE $r_imp cm"
