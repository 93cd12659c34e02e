#!/usr/bin/env python3
"""Wake-up latency histograms of `imp latency`: the loop beside cyclictest, same run.

  plot_latency.py --csv latency_histogram.csv --out latency_histogram.png [--label TEXT]

The CSV has the columns latency_us, loop_wake, cyclictest_wake, loop_compute (1 µs buckets).
Exits 2 with a message on stderr when matplotlib is missing or the CSV is unreadable.
"""
import argparse
import csv
import sys


def fail(msg):
    print("plot_latency.py: " + msg, file=sys.stderr)
    sys.exit(2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--csv", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--label", default="loop")
    a = ap.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        fail("matplotlib is not installed for %s (Debian: apt-get install python3-matplotlib)"
             % sys.executable)
    cols = {"latency_us": [], "loop_wake": [], "cyclictest_wake": [], "loop_compute": []}
    try:
        with open(a.csv, newline="") as f:
            for row in csv.DictReader(f):
                for k in cols:
                    cols[k].append(float(row[k]))
    except (OSError, KeyError, ValueError) as e:
        fail("cannot read %s: %s" % (a.csv, e))
    x = cols["latency_us"]
    fig, axes = plt.subplots(2, 1, figsize=(10, 7))
    ax = axes[0]
    ax.step(x, cols["loop_wake"], where="mid", color="tab:blue", label=a.label)
    ax.step(x, cols["cyclictest_wake"], where="mid", color="tab:orange", label="cyclictest")
    ax.set_yscale("log")
    ax.set_xscale("symlog", linthresh=100)
    ax.set_xlim(left=0)
    ax.set_xlabel("wake-up latency [µs] (above the histogram range: not drawn, see results.json)")
    ax.set_ylabel("ticks")
    ax.set_title("wake-up latency, same run, same period and priority")
    ax.legend(fontsize=8)
    ax.grid(True, lw=0.3)
    ax = axes[1]
    ax.step(x, cols["loop_compute"], where="mid", color="tab:green")
    ax.set_yscale("log")
    ax.set_xscale("symlog", linthresh=100)
    ax.set_xlim(left=0)
    ax.set_xlabel("compute time per tick [µs]")
    ax.set_ylabel("ticks")
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
