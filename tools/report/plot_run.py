#!/usr/bin/env python3
"""Plots of one evaluated run, from the CSV logs that the report writer leaves
(layout: docs/results-format.md).

  plot_run.py --samples samples.csv [--frames frames.csv] --out DIR [--title TEXT]

Writes into DIR:
  paths.png      planned (IMP), executed (Robot), baseline (DVP/DVPO) and true tool-tip
                 paths, top view (x–y) and front view (x–z), base frame, cm
  errors.png     r, θ, φ and α/β errors over time for every track present
  occlusion.png  the fraction of the object hidden by the robot over time (needs --frames)
Exits 2 with a message on stderr when matplotlib is missing or an input is unreadable.
"""
import argparse
import csv
import math
import os
import sys

TRACKS = [("IMP", "tab:blue", "planned (IMP)"), ("Robot", "tab:pink", "executed (Robot)"),
          ("DVP", "tab:gray", "DVP"), ("DVPO", "tab:orange", "DVPO")]


def fail(msg):
    print("plot_run.py: " + msg, file=sys.stderr)
    sys.exit(2)


def read_csv(path):
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        fail("cannot read %s: %s" % (path, e))


def num(row, key):
    v = row.get(key, "")
    if v is None or v == "":
        return None
    try:
        x = float(v)
    except ValueError:
        return None
    return x if math.isfinite(x) else None


def series(rows, keys, scale=1.0):
    """Rows where every key has a value: (t, [values...])."""
    t, cols = [], [[] for _ in keys]
    for r in rows:
        vals = [num(r, k) for k in keys]
        tt = num(r, "t_s")
        if tt is None or any(v is None for v in vals):
            continue
        t.append(tt)
        for c, v in zip(cols, vals):
            c.append(v * scale)
    return t, cols


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", required=True)
    ap.add_argument("--frames")
    ap.add_argument("--out", required=True)
    ap.add_argument("--title", default="")
    a = ap.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        fail("matplotlib is not installed for %s (Debian: apt-get install python3-matplotlib)"
             % sys.executable)
    rows = read_csv(a.samples)
    if not rows:
        fail("%s has no samples" % a.samples)
    os.makedirs(a.out, exist_ok=True)
    suffix = (" — " + a.title) if a.title else ""

    # --- paths: top (x–y) and front (x–z) view, cm --------------------------------------------
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.5))
    views = [("top view", "x", "y"), ("front view", "x", "z")]
    for ax, (name, h, v) in zip(axes, views):
        _, (th, tv) = series(rows, ["true_" + h, "true_" + v], 100.0)
        # Baselines underneath (they are the noisy ones), IMP, Robot and the truth on top.
        for track, color, label in TRACKS:
            _, (ph, pv) = series(rows, [track + "_tip_" + h, track + "_tip_" + v], 100.0)
            if ph:
                baseline = track.lower().startswith("dvp")
                ax.plot(ph, pv, color=color, lw=0.6 if baseline else 1.2, label=label,
                        alpha=0.45 if baseline else 1.0, zorder=1 if baseline else 3)
        ax.plot(th, tv, "k--", lw=1.2, label="true (ground truth)", zorder=4)
        # Balloon outline at the first sample's radius.
        c = [num(rows[0], "centre_" + h), num(rows[0], "centre_" + v)]
        R = num(rows[0], "radius_m")
        if None not in c and R:
            angles = [i * 2 * math.pi / 200 for i in range(201)]
            if name == "top view":
                ax.plot([100 * (c[0] + R * math.cos(t)) for t in angles],
                        [100 * (c[1] + R * math.sin(t)) for t in angles], color="0.8", lw=0.8,
                        label="balloon (first frame)")
            else:
                ax.plot([100 * (c[0] + R * math.cos(t)) for t in angles[:101]],
                        [100 * (c[1] + R * math.sin(t)) for t in angles[:101]], color="0.8",
                        lw=0.8, label="balloon (first frame)")
        ax.set_xlabel(h + " [cm]")
        ax.set_ylabel(v + " [cm]")
        ax.set_title(name + suffix)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, lw=0.3)
    axes[0].legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "paths.png"), dpi=110)
    plt.close(fig)

    # --- errors over time ------------------------------------------------------------------------
    quantities = [("err_r_m", "r error [cm]"), ("err_theta_rad", "θ error [10⁻² rad]"),
                  ("err_phi_rad", "φ error [10⁻² rad]"), ("err_angle_rad", "α / β [10⁻² rad]")]
    fig, axes = plt.subplots(4, 1, figsize=(10, 10), sharex=True)
    for ax, (key, label) in zip(axes, quantities):
        for track, color, tlabel in TRACKS:
            t, (e,) = series(rows, [track + "_" + key], 100.0)
            if t:
                ax.plot(t, e, color=color, lw=0.8, label=tlabel)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel(label)
        ax.grid(True, lw=0.3)
    axes[0].legend(fontsize=8, ncol=4, loc="upper right")
    axes[0].set_title("errors against the ground truth" + suffix)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "errors.png"), dpi=110)
    plt.close(fig)

    # --- occlusion fraction ----------------------------------------------------------------------
    if a.frames:
        frames = read_csv(a.frames)
        t, (occ,) = series(frames, ["occlusion_fraction"], 100.0)
        fig, ax = plt.subplots(figsize=(10, 3.2))
        ax.plot(t, occ, color="tab:red", lw=1.0)
        ax.set_ylim(0, 100)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("object hidden by the robot [%]")
        ax.set_title("robot occlusion" + suffix)
        ax.grid(True, lw=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(a.out, "occlusion.png"), dpi=110)
        plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
