#!/usr/bin/env python3
"""The paper's Fig. 12: contact force against the commanded normal offset while the offset is
ramped down, for the still R_min and R_max balloons (dashed, with fitted lines: the band) and
the deforming balloon (green), one panel per controller gain level.

  plot_force.py --out fig12.png --panel TITLE RMIN.csv RMAX.csv DEFORMING.csv [DEFORMING2.csv]
                [--panel ...] [--limit N]

Each CSV has the columns t_s, offset_m, force_n, in_contact (docs/results-format.md).
Exits 2 with a message on stderr when matplotlib is missing or an input is unreadable.
"""
import argparse
import csv
import math
import sys


def deforming_label(path):
    """'force_panel0_deforming_0.5 Hz.csv' -> 'deforming 0.5 Hz'."""
    name = path.split("/")[-1]
    if name.endswith(".csv"):
        name = name[:-4]
    tail = name.split("_deforming_", 1)
    return "deforming " + tail[1] if len(tail) == 2 else "deforming (%s)" % name


def fail(msg):
    print("plot_force.py: " + msg, file=sys.stderr)
    sys.exit(2)


def read(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail("cannot read %s: %s" % (path, e))
    out = []
    for r in rows:
        try:
            d, fz, c = float(r["offset_m"]), float(r["force_n"]), int(r["in_contact"])
        except (KeyError, ValueError):
            fail("%s: needs numeric columns offset_m, force_n, in_contact" % path)
        if math.isfinite(d) and math.isfinite(fz):
            out.append((d, fz, c))
    return out


def fit(points):
    xs = [-d for d, _, c in points if c]
    ys = [f for _, f, c in points if c]
    n = len(xs)
    if n < 2:
        return None
    sx, sy = sum(xs), sum(ys)
    sxx = sum(x * x for x in xs)
    sxy = sum(x * y for x, y in zip(xs, ys))
    den = n * sxx - sx * sx
    if abs(den) < 1e-18:
        return None
    k = (n * sxy - sx * sy) / den
    return k, (sy - k * sx) / n, min(xs), max(xs)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--panel", nargs="+", action="append", required=True,
                    metavar="TITLE RMIN RMAX DEFORMING")
    ap.add_argument("--limit", type=float, default=None, help="force limit [N] to draw")
    a = ap.parse_args()
    for p in a.panel:
        if len(p) < 4:
            fail("--panel needs TITLE RMIN.csv RMAX.csv DEFORMING.csv [...], got %r" % p)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        fail("matplotlib is not installed for %s (Debian: apt-get install python3-matplotlib)"
             % sys.executable)
    fig, axes = plt.subplots(len(a.panel), 1, figsize=(8, 4.2 * len(a.panel)), squeeze=False)
    for ax, (title, rmin, rmax, *deforming) in zip(axes[:, 0], a.panel):
        for path, color, label in [(rmin, "tab:red", "still R_min"),
                                   (rmax, "tab:blue", "still R_max")]:
            pts = read(path)
            ax.plot([-100 * d for d, _, _ in pts], [f for _, f, _ in pts], "--", color=color,
                    lw=1.0, label=label)
            line = fit(pts)
            if line:
                k, b, x0, x1 = line
                ax.plot([100 * x0, 100 * x1], [k * x0 + b, k * x1 + b], color=color, lw=0.6,
                        alpha=0.6)
        greens = ["tab:green", "darkgreen"]
        for i, path in enumerate(deforming):
            pts = read(path)
            ax.plot([-100 * d for d, _, _ in pts], [f for _, f, _ in pts],
                    color=greens[i % 2], lw=1.0, label=deforming_label(path))
        if a.limit is not None:
            ax.axhline(a.limit, color="k", lw=0.8, ls=":", label="force limit")
        ax.set_xlabel("−d: commanded depth below the tracked surface [cm]")
        ax.set_ylabel("contact force along the normal [N]")
        ax.set_title(title)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
