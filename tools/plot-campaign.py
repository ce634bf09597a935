#!/usr/bin/env python3
"""Plots a `deckhand sim --runs N` campaign: where each run touched down, over the target's
outline, and the cumulative distribution of the touchdown offset.

    plot-campaign.py RUNS_CSV OUTLINE_CSV OUTDIR [TITLE]

RUNS_CSV is the campaign's runs.csv (`sim::runs_csv_row`), OUTLINE_CSV the target's outline
(`sim::target_outline_csv`: polyline,x_m,y_m). Writes OUTDIR/touchdowns.png (landed runs as
dots, crashes as crosses, the p95 offset as a circle) and OUTDIR/offset-cdf.png. Called by
`deckhand sim --runs N --plot DIR`. Exit status: 0 written, 2 bad input (named file and line),
3 matplotlib missing.
"""
import argparse
import csv
import math
import os
import sys

RUN_COLUMNS = ("run", "landed", "crashed", "touched_down", "touchdown_x_m", "touchdown_y_m",
               "touchdown_offset_m")


def fail(code, message):
    print(f"plot-campaign: {message}", file=sys.stderr)
    sys.exit(code)


def read_runs(path):
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = [c for c in RUN_COLUMNS if c not in (reader.fieldnames or [])]
            if missing:
                fail(2, f"{path}:1: missing column(s) {', '.join(missing)}")
            runs = []
            for line, row in enumerate(reader, start=2):
                try:
                    touched = row["touched_down"] == "1"
                    runs.append({
                        "run": int(row["run"]),
                        "landed": row["landed"] == "1",
                        "crashed": row["crashed"] == "1",
                        "touched": touched,
                        "x": float(row["touchdown_x_m"]) if touched else None,
                        "y": float(row["touchdown_y_m"]) if touched else None,
                        "offset": float(row["touchdown_offset_m"]) if touched else None,
                    })
                except (TypeError, ValueError) as e:
                    fail(2, f"{path}:{line}: {e}")
            return runs
    except OSError as e:
        fail(2, f"{path}: {e.strerror}")


def read_outline(path):
    lines = {}
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            if reader.fieldnames is None or any(
                    c not in reader.fieldnames for c in ("polyline", "x_m", "y_m")):
                fail(2, f"{path}:1: needs the columns polyline,x_m,y_m")
            for line, row in enumerate(reader, start=2):
                try:
                    lines.setdefault(int(row["polyline"]), []).append(
                        (float(row["x_m"]), float(row["y_m"])))
                except (TypeError, ValueError) as e:
                    fail(2, f"{path}:{line}: {e}")
    except OSError as e:
        fail(2, f"{path}: {e.strerror}")
    return [lines[k] for k in sorted(lines)]


def percentile(sorted_values, q):
    if not sorted_values:
        return math.nan
    h = q * (len(sorted_values) - 1)
    lo = int(h)
    if lo + 1 >= len(sorted_values):
        return sorted_values[-1]
    return sorted_values[lo] + (h - lo) * (sorted_values[lo + 1] - sorted_values[lo])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs_csv")
    ap.add_argument("outline_csv")
    ap.add_argument("outdir")
    ap.add_argument("title", nargs="?", default="campaign")
    a = ap.parse_args()
    runs = read_runs(a.runs_csv)
    outline = read_outline(a.outline_csv)
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        fail(3, "python3-matplotlib is not installed (Debian: apt-get install python3-matplotlib)")
    os.makedirs(a.outdir, exist_ok=True)

    touched = [r for r in runs if r["touched"]]
    offsets = sorted(r["offset"] for r in touched)
    p95 = percentile(offsets, 0.95)

    # Touchdown points in the deck frame, seen from above with x (forward) up and y right, as
    # the target's SPEC drawings are.
    fig, ax = plt.subplots(figsize=(7, 7))
    for poly in outline:
        ax.plot([p[1] * 100 for p in poly], [p[0] * 100 for p in poly], color="0.45", lw=1)
    landed = [r for r in touched if r["landed"]]
    other = [r for r in touched if not r["landed"] and not r["crashed"]]
    crashed = [r for r in touched if r["crashed"]]
    ax.scatter([r["y"] * 100 for r in landed], [r["x"] * 100 for r in landed], s=10,
               color="tab:blue", label=f"landed ({len(landed)})", zorder=3)
    if other:
        ax.scatter([r["y"] * 100 for r in other], [r["x"] * 100 for r in other], s=14,
                   color="tab:orange", marker="s", label=f"touched down, not disarmed "
                   f"({len(other)})", zorder=3)
    if crashed:
        ax.scatter([r["y"] * 100 for r in crashed], [r["x"] * 100 for r in crashed], s=30,
                   color="tab:red", marker="x", label=f"crash ({len(crashed)})", zorder=4)
    if math.isfinite(p95):
        t = [2 * math.pi * k / 180 for k in range(181)]
        ax.plot([p95 * 100 * math.cos(v) for v in t], [p95 * 100 * math.sin(v) for v in t],
                color="tab:green", lw=1, ls="--", label=f"p95 offset {p95 * 100:.3g} cm")
    ax.set_aspect("equal")
    ax.set_xlabel("y (right) [cm]")
    ax.set_ylabel("x (forward) [cm]")
    ax.set_title(f"{a.title}: touchdown points, {len(touched)} of {len(runs)} runs")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(a.outdir, "touchdowns.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    if offsets:
        n = len(offsets)
        ax.step([o * 100 for o in offsets], [(k + 1) / n for k in range(n)], where="post",
                color="tab:blue")
        ax.axhline(0.95, color="0.6", lw=0.8, ls=":")
        ax.axvline(p95 * 100, color="tab:green", lw=1, ls="--",
                   label=f"p95 {p95 * 100:.3g} cm")
        ax.legend(loc="lower right")
    ax.set_xlabel("touchdown offset from the target's centre [cm]")
    ax.set_ylabel("fraction of touchdowns")
    ax.set_ylim(0, 1.02)
    ax.set_title(f"{a.title}: touchdown offset, CDF")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(a.outdir, "offset-cdf.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
