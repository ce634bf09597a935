#!/usr/bin/python3
"""Replay CSV against its truth (issue 18): detection, RMSE, worst errors, and whether σ keeps
its promise — the fraction of ok frames within 5σ and the median |error|/σ per axis.

  tools/pose-eval.py POSES.csv TRUTH.csv [--bands] [--pnp]

--bands splits the figures by altitude band (30-51, 51-66, 66-90 cm); --pnp evaluates the
pnp_* columns (the lights-only PnP) instead of the pose. Standard library only.
"""
import argparse
import csv
import math
import statistics
import sys

AXES = ["x", "y", "z", "roll", "pitch", "yaw"]


def load(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def wrap180(a):
    return (a + 180.0) % 360.0 - 180.0


def figures(rows, label):
    ok = [r for r in rows if r["ok"]]
    out = [f"{label}: {len(ok)}/{len(rows)} ok ({100.0 * len(ok) / max(1, len(rows)):.1f} %)"]
    if not ok:
        return "\n".join(out)
    err = [[r["e"][i] for r in ok] for i in range(6)]
    rmse = [math.sqrt(sum(e * e for e in v) / len(v)) for v in err]
    lat = math.hypot(rmse[0], rmse[1])
    tilt = math.sqrt(0.5 * (rmse[3] ** 2 + rmse[4] ** 2))
    worst_lat = max(math.hypot(r["e"][0], r["e"][1]) for r in ok)
    worst_tilt = max(max(abs(r["e"][3]), abs(r["e"][4])) for r in ok)
    bad = sum(1 for r in ok if math.hypot(r["e"][0], r["e"][1]) > 0.01 or
              max(abs(r["e"][3]), abs(r["e"][4])) > 1.0)
    out.append(f"  lateral RMSE {lat * 100:.4f} cm, roll/pitch RMSE {tilt:.4f} deg, "
               f"z {rmse[2] * 100:.4f} cm, yaw {rmse[5]:.4f} deg")
    out.append(f"  worst lateral {worst_lat * 100:.3f} cm, worst roll/pitch {worst_tilt:.3f} deg, "
               f"ok frames past 1 cm / 1 deg: {bad}")
    if all(r["s"] is not None for r in ok):
        within, med = [], []
        for i in range(6):
            ratios = [abs(r["e"][i]) / r["s"][i] for r in ok if r["s"][i] > 0]
            within.append(100.0 * sum(1 for q in ratios if q <= 5) / max(1, len(ratios)))
            med.append(statistics.median(ratios) if ratios else float("nan"))
        out.append("  within 5σ %: " + " ".join(f"{a} {w:.1f}" for a, w in zip(AXES, within)))
        out.append("  median |e|/σ: " + " ".join(f"{a} {m:.2f}" for a, m in zip(AXES, med)))
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("poses")
    ap.add_argument("truth")
    ap.add_argument("--bands", action="store_true")
    ap.add_argument("--pnp", action="store_true")
    a = ap.parse_args()
    truth = {int(r["frame"]): r for r in load(a.truth)}
    rows = []
    flags = {}
    for r in load(a.poses):
        fr = int(r["frame"])
        t = truth.get(fr)
        if t is None:
            continue
        f = int(r["flags"], 16) if r.get("flags") else 0
        for bit in range(32):
            if f & (1 << bit):
                flags[bit] = flags.get(bit, 0) + 1
        row = {"ok": r["status"] == "ok", "h": -float(t["z_m"]), "e": None, "s": None}
        if row["ok"]:
            keys = ["x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg"]
            if a.pnp:
                keys = ["pnp_x_m", "pnp_y_m", "pnp_z_m", "pnp_roll_deg", "pnp_pitch_deg",
                        "pnp_yaw_deg"]
            tk = ["x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg"]
            e = [float(r[k]) - float(t[tk[i]]) for i, k in enumerate(keys)]
            for i in range(3, 6):
                e[i] = wrap180(e[i])
            row["e"] = e
            if not a.pnp and r.get("sx_m"):
                row["s"] = [float(r[k]) for k in ["sx_m", "sy_m", "sz_m", "sroll_deg",
                                                  "spitch_deg", "syaw_deg"]]
        rows.append(row)
    print(figures(rows, "all"))
    if a.bands:
        for lo, hi in [(0.30, 0.51), (0.51, 0.66), (0.66, 0.90)]:
            print(figures([r for r in rows if lo <= r["h"] < hi], f"{lo:.2f}-{hi:.2f} m"))
    print("flags: " + ", ".join(f"bit{b}={n}" for b, n in sorted(flags.items())))


if __name__ == "__main__":
    sys.exit(main())
