#!/usr/bin/env python3
"""Where a real-time loop's wake-up latency goes, from a kernel trace (tracefs).

  wakeup_trace.py record --out TRACE [--cpus LIST] [--buffer-kb N] -- COMMAND [ARGS...]
  wakeup_trace.py analyse --trace TRACE [--telemetry CSV] [--period-us P] [--min-wakes N]
  wakeup_trace.py frames --telemetry CSV [--slot-ms S] [--quantile Q]

record (root): turns on the scheduler and system-call events of tracefs on the CPUs LIST
(default: all) with the CLOCK_MONOTONIC trace clock, runs COMMAND, writes the trace to TRACE
and puts every tracefs setting it touched back as it found it. Typically:

  wakeup_trace.py record --out /tmp/lat/trace.txt --cpus 1 -- \\
      imp latency --seconds 20 --loop processes --cpu 1 --out /tmp/lat

analyse: for every real-time thread (SCHED_FIFO/RR: kernel priority below 100) that woke at
least N times (default 100), splits each wake-up of clock_nanosleep into
  waking -> switched in         the scheduler: from the timer's wake-up to the thread on the CPU
  switched in -> syscall exit   the kernel's return path out of clock_nanosleep
  syscall exit -> next syscall  user mode until the thread's next system call
  switched in -> next syscall   the last two together, per wake-up
and prints the percentiles (nearest rank, µs). With --telemetry (imp-target's --telemetry CSV:
t_ns, wake_latency_ns; the same monotonic clock) it also measures, for the thread named
imp-target, each tick from its own deadline: deadline -> timer waking, -> switched in, and
syscall exit -> the loop's clock read, so the measured wake-up latency is split exactly.
With --period-us (5000 for 200 Hz) every loop, cyclictest too, gets the delays from its earliest
phase in the period, its deadline up to the run's smallest delay (a few µs).

frames (no trace needed): imp-target's ticks of a three-process run (imp latency --loop
processes, imp dry-run --processes) by the time from the latest camera capture to the tick's
deadline, in slots of S ms (default 5/3: at 200 Hz beside a 30 Hz camera a tick can fall only
at multiples of it in the frame cycle), with how many of each slot's ticks are among the run's
slowest (wake-up latency at or above its Q quantile, default 0.99). A load that follows the
frames (rendering, transport) shows as slots holding more than their share of slow ticks.
Captures are the telemetry's own: t_ns - snapshot_age_ns at each new snapshot_sequence.

Exit status: 0 done, 2 bad arguments or unreadable input (the message says which).
"""
import argparse
import bisect
import csv
import os
import re
import subprocess
import sys

TRACEFS = "/sys/kernel/tracing"
EVENTS = ["sched:sched_switch", "sched:sched_waking", "raw_syscalls:sys_enter",
          "raw_syscalls:sys_exit"]
NR_CLOCK_NANOSLEEP = 230  # x86-64; aarch64's is 115 (--nr)
LINE = re.compile(r"^\s*(.+?)-(\d+)\s+\[(\d+)\]\s+\S+\s+(\d+\.\d+):\s+(\w+):\s?(.*)$")
SWITCH_IN = re.compile(r"next_comm=(.+?) next_pid=(\d+) next_prio=(\d+)")
WAKING = re.compile(r"comm=(.+?) pid=(\d+) prio=(\d+)")
SYSCALL = re.compile(r"NR (-?\d+)")


def fail(msg):
    print("wakeup_trace.py: " + msg, file=sys.stderr)
    sys.exit(2)


# ---------------------------------------------------------------- record

def _read(name):
    with open(os.path.join(TRACEFS, name)) as f:
        return f.read()


def _write(name, text):
    with open(os.path.join(TRACEFS, name), "w") as f:
        f.write(text)


def _append(name, text):
    # O_APPEND adds to tracefs lists (set_event) instead of replacing them; Python's "a" mode
    # also seeks, which tracefs refuses.
    fd = os.open(os.path.join(TRACEFS, name), os.O_WRONLY | os.O_APPEND)
    try:
        os.write(fd, text.encode())
    finally:
        os.close(fd)


def _current_clock():
    # trace_clock reads "[local] global counter ... mono ..." with the chosen one bracketed.
    m = re.search(r"\[(\S+)\]", _read("trace_clock"))
    return m.group(1) if m else "local"


def _cpumask(cpus):
    mask = 0
    for part in cpus.split(","):
        if not part.strip().isdigit():
            fail("--cpus wants a comma-separated list of CPU numbers, got '%s'" % cpus)
        mask |= 1 << int(part)
    return "%x" % mask


def record(a):
    if not a.command:
        fail("record: no command given after --")
    if os.geteuid() != 0:
        fail("record needs root (tracefs); run it with sudo, or record the trace yourself "
             "and use 'analyse'")
    if not os.path.isdir(os.path.join(TRACEFS, "events")):
        rc = subprocess.call(["mount", "-t", "tracefs", "nodev", TRACEFS])
        if rc != 0 or not os.path.isdir(os.path.join(TRACEFS, "events")):
            fail("tracefs is not available at %s (kernel without CONFIG_FTRACE?)" % TRACEFS)
    saved = {k: _read(k) for k in ("tracing_on", "set_event", "tracing_cpumask",
                                   "buffer_size_kb")}
    saved_clock = _current_clock()
    rc = 1
    try:
        _write("tracing_on", "0")
        _write("trace", "")
        _write("trace_clock", "mono")
        if a.cpus:
            _write("tracing_cpumask", _cpumask(a.cpus))
        _write("buffer_size_kb", str(a.buffer_kb))
        _write("set_event", "")
        for e in EVENTS:
            _append("set_event", e + "\n")
        _write("tracing_on", "1")
        print("wakeup_trace.py: tracing %s on CPUs %s; running: %s"
              % (", ".join(EVENTS), a.cpus or "all", " ".join(a.command)), file=sys.stderr)
        try:
            rc = subprocess.call(a.command)
        except OSError as e:
            fail("cannot run %s: %s" % (a.command[0], e))
        _write("tracing_on", "0")
        with open(os.path.join(TRACEFS, "trace")) as src, open(a.out, "w") as dst:
            for line in src:
                dst.write(line)
    finally:
        _write("tracing_on", "0")
        _write("set_event", "")
        for line in saved["set_event"].split():
            _append("set_event", line + "\n")
        _write("trace_clock", saved_clock)
        _write("tracing_cpumask", saved["tracing_cpumask"].strip())
        _write("buffer_size_kb", saved["buffer_size_kb"].split()[0])
        _write("trace", "")
        _write("tracing_on", saved["tracing_on"].strip())
    print("wakeup_trace.py: wrote %s (the command exited %d)" % (a.out, rc), file=sys.stderr)
    return 0


# ---------------------------------------------------------------- analyse

def percentile(values, q):
    """Nearest rank, as imp latency reports them."""
    s = sorted(values)
    if not s:
        return float("nan")
    k = max(0, min(len(s) - 1, int(-(-q * len(s) // 1)) - 1))
    return s[k]


class Thread:
    def __init__(self, comm, pid):
        self.comm, self.pid = comm, pid
        self.waking = []       # timestamps [s]
        self.switch_in = []
        self.sleep_exit = []   # clock_nanosleep returns
        self.sys_enter = []    # every system call entry
        self.phase = None      # the step of the current wake-up
        self.t = {}
        self.splits = {"waking -> switched in": [], "switched in -> syscall exit": [],
                       "syscall exit -> next syscall": [],
                       "switched in -> next syscall": []}


def parse(path, nr_sleep):
    threads = {}   # pid -> Thread (real-time ones, found by their priority)
    rt_pids = set()
    events = 0
    try:
        f = open(path, errors="replace")
    except OSError as e:
        fail("cannot read %s: %s" % (path, e.strerror))
    with f:
        for line in f:
            m = LINE.match(line)
            if not m:
                continue
            comm, pid, _cpu, ts, event, rest = m.groups()
            ts = float(ts)
            pid = int(pid)
            events += 1
            if event == "sched_switch":
                s = SWITCH_IN.search(rest)
                if s and int(s.group(3)) < 100:
                    p = int(s.group(2))
                    th = threads.setdefault(p, Thread(s.group(1), p))
                    rt_pids.add(p)
                    th.switch_in.append(ts)
                    if th.phase == "waking":
                        th.splits["waking -> switched in"].append(ts - th.t["waking"])
                    th.phase, th.t["in"] = "in", ts
            elif event == "sched_waking":
                s = WAKING.search(rest)
                if s and int(s.group(3)) < 100:
                    p = int(s.group(2))
                    th = threads.setdefault(p, Thread(s.group(1), p))
                    th.waking.append(ts)
                    th.phase, th.t["waking"] = "waking", ts
            elif pid in rt_pids and event in ("sys_exit", "sys_enter"):
                th = threads[pid]
                s = SYSCALL.search(rest)
                nr = int(s.group(1)) if s else -1
                if event == "sys_exit" and nr == nr_sleep:
                    th.sleep_exit.append(ts)
                    if th.phase == "in":  # a return without a sleep (deadline past) is not
                        th.splits["switched in -> syscall exit"].append(ts - th.t["in"])
                        th.phase, th.t["exit"] = "exit", ts
                    else:
                        th.phase = None
                elif event == "sys_enter":
                    th.sys_enter.append(ts)
                    if th.phase == "exit":
                        th.splits["syscall exit -> next syscall"].append(ts - th.t["exit"])
                        th.splits["switched in -> next syscall"].append(ts - th.t["in"])
                    th.phase = None
    if events == 0:
        fail("%s holds no trace events (is it a tracefs 'trace' file?)" % path)
    return threads


def telemetry_rows(path, columns):
    """Each row of imp-target's telemetry CSV as a tuple of the integer columns named."""
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = [c for c in columns if c not in (reader.fieldnames or [])]
            if missing:
                fail("%s: no column %s (is it imp-target's --telemetry CSV?)"
                     % (path, ", ".join(missing)))
            for row in reader:
                try:
                    yield tuple(int(row[c]) for c in columns)
                except (TypeError, ValueError):
                    fail("%s: a row without integer %s" % (path, ", ".join(columns)))
    except OSError as e:
        fail("cannot read %s: %s" % (path, e.strerror))


def read_telemetry(path):
    ticks = list(telemetry_rows(path, ("t_ns", "wake_latency_ns")))
    if not ticks:
        fail("%s holds no ticks" % path)
    return ticks


def tick_splits(th, ticks):
    """Each tick of the loop from its deadline (telemetry) through the trace's events."""
    out = {"deadline -> timer waking": [], "deadline -> switched in": [],
           "switched in -> clock read": [], "syscall exit -> clock read": [],
           "measured wake-up latency": []}
    used = 0
    for t_ns, wake_ns in ticks:
        now, deadline = t_ns * 1e-9, (t_ns - wake_ns) * 1e-9
        # The events of this wake-up lie between the deadline and the clock read; a tick
        # outside the trace has none there.
        i = bisect.bisect_left(th.waking, deadline - 1e-6)
        j = bisect.bisect_left(th.switch_in, deadline)
        k = bisect.bisect_right(th.sleep_exit, now) - 1
        if j >= len(th.switch_in) or k < 0 or th.switch_in[j] > now or th.sleep_exit[k] < deadline:
            continue
        used += 1
        if i < len(th.waking) and th.waking[i] <= now:
            out["deadline -> timer waking"].append(th.waking[i] - deadline)
        out["deadline -> switched in"].append(th.switch_in[j] - deadline)
        out["switched in -> clock read"].append(now - th.switch_in[j])
        out["syscall exit -> clock read"].append(now - th.sleep_exit[k])
        out["measured wake-up latency"].append(now - deadline)
    return out, used


def phase_rows(th, period_s):
    """Deadlines estimated for a loop of fixed period without telemetry (cyclictest): its
    deadlines are t0 + k·period, so each wake-up's offset in the period, less the run's
    earliest offset (its 0.1st percentile), is its delay from the deadline plus that smallest
    delay."""
    if not th.waking or not th.switch_in:
        return {}
    phase = [w % period_s for w in th.waking]
    # Wake-ups straddling the period boundary: unwrap around the median offset.
    med = sorted(phase)[len(phase) // 2]
    phase = [p - period_s if p - med > period_s / 2 else p + period_s if med - p > period_s / 2
             else p for p in phase]
    base = percentile(phase, 0.001)  # not the minimum: a stray wake-up (start-up) has any phase
    rows = {"earliest phase -> timer waking": [], "earliest phase -> switched in": []}
    for w, p in zip(th.waking, phase):
        deadline = w - (p - base)
        j = bisect.bisect_left(th.switch_in, w)
        rows["earliest phase -> timer waking"].append(w - deadline)
        if j < len(th.switch_in) and th.switch_in[j] - w < period_s:
            rows["earliest phase -> switched in"].append(th.switch_in[j] - deadline)
    return rows


def print_table(title, rows):
    qs = [0.5, 0.9, 0.99, 0.999]
    print(title)
    print("  %-32s %8s %8s %8s %8s %8s %8s" % ("[µs]", "p50", "p90", "p99", "p99.9", "max", "n"))
    for name, vals in rows.items():
        if not vals:
            print("  %-32s %8s" % (name, "-"))
            continue
        us = [v * 1e6 for v in vals]
        print("  %-32s " % name + " ".join("%8.1f" % percentile(us, q) for q in qs)
              + " %8.1f %8d" % (max(us), len(us)))


def analyse(a):
    threads = parse(a.trace, a.nr)
    shown = [th for th in threads.values() if len(th.switch_in) >= a.min_wakes]
    if not shown:
        fail("no real-time thread woke %d times in %s (were sched_switch and sched_waking "
             "traced, and the loop SCHED_FIFO?)" % (a.min_wakes, a.trace))
    for th in sorted(shown, key=lambda t: (t.comm, t.pid)):
        rows = dict(th.splits)
        if a.period_us:
            rows.update(phase_rows(th, a.period_us * 1e-6))
        print_table("%s (pid %d): %d wake-ups" % (th.comm, th.pid, len(th.switch_in)), rows)
    if a.telemetry:
        ticks = read_telemetry(a.telemetry)
        loops = [th for th in shown if th.comm == "imp-target"]
        if not loops:
            fail("no real-time imp-target thread in %s to match --telemetry with" % a.trace)
        th = max(loops, key=lambda t: len(t.switch_in))
        rows, used = tick_splits(th, ticks)
        if used == 0:
            fail("no tick of %s falls inside the trace (was it recorded with trace_clock "
                 "mono, during the same run?)" % a.telemetry)
        print_table("imp-target (pid %d), %d of %d ticks from their deadlines (telemetry)"
                    % (th.pid, used, len(ticks)), rows)
    return 0


def read_frame_telemetry(path):
    """(deadline_ns, wake_ns) of every tick with a measured wake-up, and the capture instants
    [ns] of the snapshots it used, in order."""
    ticks, captures, last = [], [], 0
    columns = ("t_ns", "wake_latency_ns", "snapshot_sequence", "snapshot_age_ns")
    for t, wake, seq, age in telemetry_rows(path, columns):
        if wake >= 0:
            ticks.append((t - wake, wake))
        if seq != 0 and seq != last and age >= 0:
            captures.append(t - age)
        last = seq
    if not ticks:
        fail("%s holds no ticks with a wake-up latency" % path)
    if len(captures) < 2:
        fail("%s holds fewer than two snapshots: no camera captures to measure from (a run "
             "without imp host, such as --loop sim, has none)" % path)
    return ticks, sorted(captures)


def frames(a):
    ticks, captures = read_frame_telemetry(a.telemetry)
    gaps = sorted(b - c for c, b in zip(captures, captures[1:]))
    frame_ns = gaps[len(gaps) // 2]
    slot_ns = a.slot_ms * 1e6
    threshold = percentile([w for _, w in ticks], a.quantile)
    nslots = max(1, int(-(-frame_ns // slot_ns)))
    counts, slow = [0] * nslots, [0] * nslots
    skipped = 0
    for deadline, wake in ticks:
        i = bisect.bisect_right(captures, deadline) - 1
        since = deadline - captures[i] if i >= 0 else -1
        # Before the first capture, or after a frame that never reached the target: no slot.
        if since < 0 or since >= frame_ns * 1.5:
            skipped += 1
            continue
        k = min(nslots - 1, int(since // slot_ns))
        counts[k] += 1
        if wake >= threshold:
            slow[k] += 1
    used, total_slow = sum(counts), sum(slow)
    print("imp-target ticks by the time from the latest camera capture to their deadline")
    print("  %d ticks in slots of %.3f ms (%d without a capture in the last 1.5 frame periods "
          "not counted); frame period %.2f ms (median capture interval); slow: wake-up at or "
          "above the %g quantile, %.1f µs" % (used, a.slot_ms, skipped, frame_ns * 1e-6,
                                             a.quantile, threshold * 1e-3))
    print("  %-22s %8s %8s %9s" % ("[ms after capture]", "ticks", "slow", "slow/tick"))
    for k in range(nslots):
        print("  %-22s %8d %8d %8.1f %%" % ("%.2f-%.2f" % (k * a.slot_ms, (k + 1) * a.slot_ms),
                                            counts[k], slow[k],
                                            100.0 * slow[k] / counts[k] if counts[k] else 0.0))
    if total_slow:
        k = max(range(nslots), key=lambda j: slow[j])
        print("the slowest ticks: %.0f %% of them in %.2f-%.2f ms after capture, which holds "
              "%.0f %% of the ticks" % (100.0 * slow[k] / total_slow, k * a.slot_ms,
                                      (k + 1) * a.slot_ms, 100.0 * counts[k] / used))
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n".join(__doc__.splitlines()[2:]))
    sub = ap.add_subparsers(dest="what")
    r = sub.add_parser("record", help="trace a command (root)")
    r.add_argument("--out", required=True, help="where to write the trace")
    r.add_argument("--cpus", default="", help="comma-separated CPUs to trace (default all)")
    r.add_argument("--buffer-kb", type=int, default=200000,
                   help="per-CPU trace buffer in KiB (default 200000: ~60 s of a 3-process run)")
    r.add_argument("command", nargs=argparse.REMAINDER, help="-- COMMAND [ARGS...]")
    n = sub.add_parser("analyse", help="split the wake-ups of a recorded trace")
    n.add_argument("--trace", required=True, help="the trace (tracefs text)")
    n.add_argument("--telemetry", help="imp-target's telemetry CSV of the same run")
    n.add_argument("--min-wakes", type=int, default=100,
                   help="show real-time threads that woke at least this often (default 100)")
    n.add_argument("--period-us", type=float, default=0.0,
                   help="the loops' period: adds each thread's delays from its earliest phase "
                        "in the period (its deadline plus the run's smallest delay)")
    n.add_argument("--nr", type=int, default=NR_CLOCK_NANOSLEEP,
                   help="clock_nanosleep's system call number (x86-64 230, aarch64 115)")
    fr = sub.add_parser("frames", help="imp-target's slow ticks by time since the camera "
                                       "capture (telemetry only)")
    fr.add_argument("--telemetry", required=True, help="imp-target's telemetry CSV")
    fr.add_argument("--slot-ms", type=float, default=5.0 / 3.0,
                    help="slot width [ms] (default 5/3: gcd of 5 ms and 33.3 ms)")
    fr.add_argument("--quantile", type=float, default=0.99,
                    help="ticks at or above this quantile of the wake-up latency are slow "
                         "(default 0.99)")
    a = ap.parse_args()
    if a.what == "frames":
        if not a.slot_ms > 0:
            fail("--slot-ms must be positive")
        if not 0 < a.quantile < 1:
            fail("--quantile must lie between 0 and 1")
        return frames(a)
    if a.what == "record":
        if a.command and a.command[0] == "--":
            a.command = a.command[1:]
        if a.buffer_kb <= 0:
            fail("--buffer-kb must be positive")
        return record(a)
    if a.what == "analyse":
        if a.min_wakes < 1:
            fail("--min-wakes must be at least 1")
        if a.period_us < 0:
            fail("--period-us must not be negative")
        return analyse(a)
    ap.print_help()
    return 2


if __name__ == "__main__":
    sys.exit(main())
