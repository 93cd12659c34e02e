#!/usr/bin/env python3
"""tools/report/wakeup_trace.py analyse on a synthetic trace whose delays are known.

Two SCHED_FIFO loops at 5 ms (a "cyclictest" and an "imp-target") wake 400 times each; every
step of a wake-up has a fixed delay except a few slow ones, so each printed percentile is known.
Bad input must end with exit status 2 and a message, never a traceback.
"""
import bisect
import math
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.environ.get("IMP_SOURCE_DIR", os.path.join(os.path.dirname(__file__),
                                                                   "..", "..", "..")),
                      "tools", "report", "wakeup_trace.py")
PERIOD = 5e-3
T0 = 1000.0  # trace seconds (the monotonic clock)
WAKES = 400


def line(comm, pid, cpu, ts, event, rest):
    return "%16s-%-7d [%03d] d..2. %.6f: %s: %s\n" % (comm, pid, cpu, ts, event, rest)


def synth(comm, pid, phase, slow_user, slow_timer):
    """Events of one loop; returns (lines, telemetry rows (t_ns, wake_ns))."""
    out, tele = [], []
    for k in range(WAKES):
        deadline = T0 + phase + k * PERIOD
        timer = 20e-6 + (500e-6 if k in slow_timer else 0.0)
        waking = deadline + timer
        switch_in = waking + 10e-6
        sys_exit = switch_in + 6e-6
        user = 8e-6 + (300e-6 if k in slow_user else 0.0)
        clock_read = sys_exit + user - 3e-6
        next_enter = sys_exit + user
        out.append(line("<idle>", 0, 1, waking, "sched_waking",
                        "comm=%s pid=%d prio=19 target_cpu=001" % (comm, pid)))
        out.append(line("<idle>", 0, 1, switch_in, "sched_switch",
                        "prev_comm=swapper/1 prev_pid=0 prev_prio=120 prev_state=R ==> "
                        "next_comm=%s next_pid=%d next_prio=19" % (comm, pid)))
        out.append(line(comm, pid, 1, sys_exit, "sys_exit", "NR 230 = 0"))
        out.append(line(comm, pid, 1, next_enter, "sys_enter", "NR 45 (3, 7ffd, 10, 60, 0, 0)"))
        out.append(line(comm, pid, 1, next_enter + 40e-6, "sys_enter",
                        "NR 230 (1, 1, 7ffd, 0, 0, 0)"))
        out.append(line(comm, pid, 1, next_enter + 41e-6, "sched_switch",
                        "prev_comm=%s prev_pid=%d prev_prio=19 prev_state=S ==> "
                        "next_comm=swapper/1 next_pid=0 next_prio=120" % (comm, pid)))
        tele.append((round(clock_read * 1e9), round((clock_read - deadline) * 1e9)))
    return out, tele


def run(*args):
    p = subprocess.run([sys.executable, SCRIPT] + list(args), capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def tables(stdout):
    """{(title prefix, row name): [p50, p90, p99, p99.9, max, n]}"""
    rows, title = {}, None
    for l in stdout.splitlines():
        if not l.startswith("  "):
            title = l.split(" (")[0]
        elif not l.strip().startswith("["):
            parts = l.split()
            name = " ".join(parts[:-6])
            rows[(title, name)] = [float(x) for x in parts[-6:]]
    return rows


class WakeupTrace(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="wakeup_trace_test.")
        cyc, _ = synth("cyclictest", 100, 0.0011, slow_user=set(), slow_timer={7})
        # Eight slow user gaps of 400 (2 %) put the p99 of imp-target's user part at +300 µs.
        imp, tele = synth("imp-target", 200, 0.0023, slow_user=set(range(3, 400, 50)),
                          slow_timer=set())
        events = sorted(cyc + imp, key=lambda l: float(l.split("] d..2. ")[1].split(":")[0]))
        cls.trace = os.path.join(cls.dir, "trace.txt")
        with open(cls.trace, "w") as f:
            f.write("# tracer: nop\n#\n")
            f.writelines(events)
        cls.tele = os.path.join(cls.dir, "telemetry.csv")
        with open(cls.tele, "w") as f:
            f.write("t_ns,mode,wake_latency_ns,compute_ns\n")
            for t_ns, w_ns in tele:
                f.write("%d,TRACKING,%d,1000\n" % (t_ns, w_ns))

    def test_splits_each_wake_up_into_its_steps(self):
        rc, out, err = run("analyse", "--trace", self.trace, "--telemetry", self.tele,
                           "--period-us", "5000")
        self.assertEqual(rc, 0, err)
        t = tables(out)
        P50, P99, MAX, N = 0, 2, 4, 5  # columns: p50 p90 p99 p99.9 max n
        expected = [
            ("cyclictest", "waking -> switched in", P50, 10.0),
            ("cyclictest", "waking -> switched in", N, WAKES),
            ("cyclictest", "switched in -> syscall exit", P50, 6.0),
            ("cyclictest", "syscall exit -> next syscall", P99, 8.0),
            ("imp-target", "waking -> switched in", P50, 10.0),
            ("imp-target", "waking -> switched in", N, WAKES),
            ("imp-target", "switched in -> syscall exit", P50, 6.0),
            ("imp-target", "syscall exit -> next syscall", P50, 8.0),
            ("imp-target", "syscall exit -> next syscall", P99, 308.0),
            ("imp-target", "switched in -> next syscall", MAX, 314.0),
            # From the deadlines of the telemetry: timer 20 µs, switched in 30, measured 41 µs
            # (clock read 3 µs before the next system call), 341 µs for the slow ones.
            ("imp-target", "deadline -> timer waking", P50, 20.0),
            ("imp-target", "deadline -> switched in", P50, 30.0),
            ("imp-target", "syscall exit -> clock read", P50, 5.0),
            ("imp-target", "measured wake-up latency", P50, 41.0),
            ("imp-target", "measured wake-up latency", MAX, 341.0),
            ("imp-target", "measured wake-up latency", N, WAKES),
            # The phase estimate without telemetry: cyclictest's one late timer (+500 µs) is
            # its max; its other wake-ups all sit at the earliest phase, so their delay reads 0.
            ("cyclictest", "earliest phase -> timer waking", P50, 0.0),
            ("cyclictest", "earliest phase -> timer waking", MAX, 500.0),
        ]
        for who, row, column, value in expected:
            self.assertAlmostEqual(t[(who, row)][column], value, delta=0.01,
                                   msg="%s: %s, column %d" % (who, row, column))

    def write(self, name, text):
        path = os.path.join(self.dir, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_refuses_bad_input_with_a_message(self):
        cases = [
            (["--trace", os.path.join(self.dir, "missing.txt")], "cannot read"),
            (["--trace", self.write("empty.txt", "# tracer: nop\nnot a trace line\n")],
             "no trace events"),
            (["--trace", self.trace, "--min-wakes", "100000"], "no real-time thread"),
            (["--trace", self.trace, "--telemetry",
              self.write("other.csv", "t_ns,wake_latency_ns\n5,1\n")], "falls inside the trace"),
            (["--trace", self.trace, "--telemetry",
              self.write("bad.csv", "t_ns,wake_latency_ns\nx,1\n")], "integer"),
        ]
        for args, message in cases:
            rc, _, err = run("analyse", *args)
            self.assertEqual(rc, 2, args)
            self.assertIn(message, err)
            self.assertNotIn("Traceback", err)

    def frame_telemetry(self, name):
        """imp-target's ticks at 200 Hz beside a 30 Hz camera whose captures fall on whole
        milliseconds (as the simulator's do): 10 µs late, but 50 µs for a deadline 5.0-6.67 ms
        after the latest capture. Returns the path and the number of slow ticks."""
        captures = [math.ceil(j * 1e9 / 30 / 1e6) * 1_000_000 for j in range(300)]
        rows, slow = [], 0
        for k in range(1, 1800):
            deadline = 1_250_000 + k * 5_000_000
            j = bisect.bisect_right(captures, deadline) - 1
            since = deadline - captures[j]
            wake = 50_000 if 5_000_000 <= since < 5_000_000 * 4 / 3 else 10_000
            slow += wake == 50_000
            t = deadline + wake
            rows.append("%d,TRACKING,%d,%d,%d\n" % (t, wake, j + 1, t - captures[j]))
        path = self.write(name, "t_ns,mode,wake_latency_ns,snapshot_sequence,"
                                "snapshot_age_ns\n" + "".join(rows))
        return path, slow

    def test_frames_finds_the_slot_after_capture_that_holds_the_slow_ticks(self):
        path, slow = self.frame_telemetry("frames.csv")
        self.assertGreater(slow, 0)
        rc, out, err = run("frames", "--telemetry", path)
        self.assertEqual(rc, 0, err)
        rows = {}
        for l in out.splitlines():
            parts = l.split()
            if l.startswith("  ") and "-" in parts[0] and parts[0][0].isdigit():
                rows[parts[0]] = (int(parts[1]), int(parts[2]))
        self.assertEqual(len(rows), 20, out)  # 33 ms (the median interval) in 5/3 ms slots
        self.assertEqual(rows["5.00-6.67"][1], slow, out)
        self.assertEqual(sum(s for _, s in rows.values()), slow, out)
        self.assertEqual(sum(n for n, _ in rows.values()), 1799, out)
        self.assertIn("100 % of them in 5.00-6.67 ms after capture", out)

    def test_frames_refuses_bad_input_with_a_message(self):
        no_snapshots = self.write("nosnap.csv", "t_ns,wake_latency_ns,snapshot_sequence,"
                                                "snapshot_age_ns\n1000,10,0,-1\n2000,10,0,-1\n")
        cases = [
            (["--telemetry", os.path.join(self.dir, "missing.csv")], "cannot read"),
            (["--telemetry", self.tele], "no column snapshot_sequence"),
            (["--telemetry", no_snapshots], "fewer than two snapshots"),
            (["--telemetry", self.write("badrow.csv", "t_ns,wake_latency_ns,snapshot_sequence,"
                                                      "snapshot_age_ns\n1,x,1,1\n")], "integer"),
            (["--telemetry", no_snapshots, "--slot-ms", "0"], "--slot-ms"),
            (["--telemetry", no_snapshots, "--quantile", "1"], "--quantile"),
        ]
        for args, message in cases:
            rc, _, err = run("frames", *args)
            self.assertEqual(rc, 2, args)
            self.assertIn(message, err)
            self.assertNotIn("Traceback", err)

    def test_record_refuses_without_root_or_command(self):
        if os.geteuid() == 0:
            rc, _, err = run("record", "--out", os.path.join(self.dir, "t.txt"))
            self.assertEqual(rc, 2)
            self.assertIn("no command", err)
        else:
            rc, _, err = run("record", "--out", os.path.join(self.dir, "t.txt"), "--", "true")
            self.assertEqual(rc, 2)
            self.assertIn("needs root", err)


if __name__ == "__main__":
    unittest.main()
