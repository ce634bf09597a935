#!/usr/bin/env python3
"""An independent renderer of the H-1 landing marker (issue 18), written from docs/SPEC.md only.

Not src/render: the camera model is OpenCV's (cv2.undistortPointsIter / cv2.projectPoints with
the SPEC §2 radial-tangential coefficients), the marker is SPEC §4's H-1 (H 0.30 × 0.18, stroke
0.04, crossbar |x| ≤ 0.02; ring outer radius 0.30, width 0.04), the frames are SPEC §1's
(T: x forward, y right, z down; body FRD; camera x_B = −y_C, y_B = x_C, z_B = z_C at the CG).
Its photometry, occluders, clutter, texture, blur, noise and JPEG are its own choices, never
tuned against the estimator.

Every pixel is sampled on an s × s grid; each sample's ray (undistorted once, cached per camera)
is cut with the deck plane z_T = 0 and with each occluder's plane z_T = −h (occluders float above
the deck: they hide what is behind them along the ray, parallax included).

Writes DUMP (GREY frames back to back, SPEC §5), DUMP.ts.csv, DUMP.truth.csv (the body pose in
T: frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg) and DUMP.meta.csv (per frame: share of the
H's paint hidden as seen by the camera, blur, noise, JPEG quality).

  h1_render.py --mode independent|smooth|gaps --count N --seed S --out DUMP
               [--occluded] [--clutter N] [--camera cam-pelican.toml] [--supersample 2]

Modes: independent — every frame a new pose (1.0–2.6 m along the axis, roll/pitch ±15°, any yaw,
the H anywhere in view), 20 fps stamps, as after a re-acquisition; smooth — a 30 fps flight;
gaps — runs of 1–6 frames of a fast flight (1.5 m/s, 120 °/s) separated by 1–10 s.
"""
import argparse
import math
import os
import sys

import cv2
import numpy as np

try:
    import tomllib
except ImportError:  # pragma: no cover
    tomllib = None

H_L, H_W, H_S, H_C = 0.15, 0.09, 0.04, 0.02  # half length, half width, stroke, crossbar half
RING_OUT, RING_IN = 0.30, 0.26
R_BC = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # columns: x_C, y_C, z_C in B


def load_camera(path):
    with open(path, "rb") as f:
        c = tomllib.load(f)
    i, d = c["intrinsics"], c["distortion"]
    K = np.array([[i["fx_px"], 0, i["cx_px"]], [0, i["fy_px"], i["cy_px"]], [0, 0, 1.0]])
    D = np.array([d["k1"], d["k2"], d["p1"], d["p2"], d.get("k3", 0.0)])
    return int(c["width_px"]), int(c["height_px"]), K, D


def rot_zyx(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1.0]])
    Ry = np.array([[cp, 0, sp], [0, 1.0, 0], [-sp, 0, cp]])
    Rx = np.array([[1.0, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return Rz @ Ry @ Rx


def rays(w, h, K, D, s, cache_dir):
    """Undistorted normalised coordinates of every sub-sample (cached): (h*s, w*s, 2)."""
    key = "rays_%dx%d_s%d_%s.npy" % (w, h, s, "_".join("%.6g" % v for v in list(K.ravel()) + list(D)))
    path = os.path.join(cache_dir, key.replace("/", "_"))
    if os.path.exists(path):
        return np.load(path)
    off = (np.arange(s) + 0.5) / s - 0.5
    u = (np.arange(w)[:, None] + off[None, :]).ravel()
    v = (np.arange(h)[:, None] + off[None, :]).ravel()
    uu, vv = np.meshgrid(u, v)
    pts = np.stack([uu.ravel(), vv.ravel()], axis=1).astype(np.float64).reshape(-1, 1, 2)
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-12)
    xn = cv2.undistortPointsIter(pts, K, D, None, None, crit).reshape(-1, 2)
    # Keep only samples whose undistortion re-projects (strong barrel: the iteration may fail).
    back, _ = cv2.projectPoints(np.concatenate([xn, np.ones((len(xn), 1))], 1).reshape(-1, 1, 3),
                                np.zeros(3), np.zeros(3), K, D)
    bad = np.linalg.norm(back.reshape(-1, 2) - pts.reshape(-1, 2), axis=1) > 1e-3
    xn[bad] = np.nan
    out = xn.reshape(h * s, w * s, 2)
    os.makedirs(cache_dir, exist_ok=True)
    np.save(path, out)
    return out


def in_h(x, y):
    ay = np.abs(y)
    return ((np.abs(x) <= H_L) & (ay >= H_W - H_S) & (ay <= H_W)) | ((np.abs(x) <= H_C) & (ay <= H_W - H_S))


def in_quad(x, y, quad):
    """Convex quadrilateral (4×2, counter-clockwise or clockwise)."""
    inside = np.ones_like(x, dtype=bool)
    sgn = None
    for k in range(4):
        a, b = quad[k], quad[(k + 1) % 4]
        c = (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])
        if sgn is None:
            area = sum((quad[(j + 1) % 4][0] - quad[j][0]) * (quad[(j + 1) % 4][1] + quad[j][1]) for j in range(4))
            sgn = -1.0 if area > 0 else 1.0
        inside &= (sgn * c) >= 0
    return inside


def random_quad(rng, centre, half_len, aspect):
    a = rng.uniform(0, math.pi)
    ca, sa = math.cos(a), math.sin(a)
    hy = half_len * aspect
    pts = [(-half_len, -hy), (half_len, -hy), (half_len, hy), (-half_len, hy)]
    return np.array([[centre[0] + ca * p - sa * q, centre[1] + sa * p + ca * q] for p, q in pts])


class Scene:
    def __init__(self, rng, occluded, clutter):
        self.paint = rng.uniform(170, 240)
        self.deck = rng.uniform(20, 75)
        self.tex = [(rng.uniform(2, 40), rng.uniform(0, 2 * math.pi), rng.uniform(0, 2 * math.pi),
                     rng.uniform(1, 6)) for _ in range(6)]
        self.grad = rng.uniform(-0.3, 0.3, size=2)
        self.clutter = []
        for _ in range(clutter):
            while True:
                c = rng.uniform(-0.9, 0.9, size=2)
                if abs(c[0]) > 0.25 or abs(c[1]) > 0.16:
                    break
            kind = rng.integers(0, 3)
            size = rng.uniform(0.02, 0.12)
            dn = rng.uniform(10, 230)
            if kind == 0:
                self.clutter.append(("quad", random_quad(rng, c, size, rng.uniform(0.2, 1.0)), dn))
            elif kind == 1:
                self.clutter.append(("disc", (c[0], c[1], size * 0.6), dn))
            else:  # a long thin stripe (deck marking, cable)
                self.clutter.append(("quad", random_quad(rng, c, rng.uniform(0.15, 0.5), 0.05), dn))
        self.occluders = []
        self.target_fraction = 0.0
        if occluded:
            self.target_fraction = rng.uniform(0.10, 0.30)
            pieces = 1 if rng.uniform() < 0.5 else 2
            gx, gy = np.meshgrid(np.arange(-H_L, H_L, 0.003), np.arange(-H_W, H_W, 0.003))
            mask = in_h(gx, gy)
            hx, hy = gx[mask], gy[mask]
            for _ in range(pieces):
                share = self.target_fraction / pieces
                k = rng.integers(0, len(hx))
                centre = (hx[k], hy[k])
                aspect = rng.uniform(0.25, 1.0)
                angle_q = random_quad(rng, (0, 0), 1.0, aspect)  # unit shape, then scaled
                lo, hi = 0.0, 0.4
                for _ in range(22):
                    mid = 0.5 * (lo + hi)
                    q = angle_q * mid + np.array(centre)
                    (lo, hi) = (mid, hi) if in_quad(hx, hy, q).mean() < share else (lo, mid)
                q = angle_q * (0.5 * (lo + hi)) + np.array(centre)
                self.occluders.append((q, rng.uniform(0.02, 0.10),
                                       rng.uniform(5, 45) if rng.uniform() < 0.5 else rng.uniform(110, 240)))

    def deck_value(self, x, y):
        v = np.full_like(x, self.deck)
        for f, p1, p2, a in self.tex:
            v += a * np.sin(f * x + p1) * np.cos(f * 0.7 * y + p2)
        v *= 1.0 + self.grad[0] * x + self.grad[1] * y
        for kind, g, dn in self.clutter:
            m = in_quad(x, y, g) if kind == "quad" else ((x - g[0]) ** 2 + (y - g[1]) ** 2 <= g[2] ** 2)
            v[m] = dn
        r2 = x * x + y * y
        paint = in_h(x, y) | ((r2 <= RING_OUT ** 2) & (r2 >= RING_IN ** 2))
        v[paint] = self.paint * (1.0 + self.grad[0] * x[paint] + self.grad[1] * y[paint])
        return v


def render(xn, pose_R, pose_p, scene, s, rng, blur, read_noise, jpeg):
    R_TC = pose_R @ R_BC
    hs, ws = xn.shape[:2]
    d = np.concatenate([xn.reshape(-1, 2), np.ones((hs * ws, 1))], 1) @ R_TC.T
    valid = np.isfinite(d[:, 0]) & (d[:, 2] > 1e-9)
    lam = np.where(valid, -pose_p[2] / np.where(valid, d[:, 2], 1.0), np.nan)
    X = pose_p[0] + lam * d[:, 0]
    Y = pose_p[1] + lam * d[:, 1]
    X = np.where(valid, X, 1e3)
    Y = np.where(valid, Y, 1e3)
    val = scene.deck_value(X, Y)
    h_paint = in_h(X, Y) & valid
    hidden = np.zeros_like(h_paint)
    for quad, height, dn in scene.occluders:
        lam_o = (-height - pose_p[2]) / np.where(valid, d[:, 2], 1.0)
        ox = pose_p[0] + lam_o * d[:, 0]
        oy = pose_p[1] + lam_o * d[:, 1]
        m = in_quad(ox, oy, quad) & valid
        val[m] = dn
        hidden |= m & h_paint
    val[~valid] = 0
    img = val.reshape(hs, ws)
    img = img.reshape(hs // s, s, ws // s, s).mean(axis=(1, 3))
    img = cv2.GaussianBlur(img, (0, 0), blur)
    # Shot noise (10 000 e⁻ at 255) and read noise.
    e = np.clip(img, 0, 255) * (10000.0 / 255.0)
    img = rng.poisson(e) * (255.0 / 10000.0) + rng.normal(0, read_noise, img.shape)
    out = np.clip(np.rint(img), 0, 255).astype(np.uint8)
    if jpeg > 0:
        ok, buf = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, int(jpeg)])
        out = cv2.imdecode(buf, cv2.IMREAD_GRAYSCALE)
    frac = hidden.sum() / max(h_paint.sum(), 1)
    return out, frac


def h_in_view(R_TB, p_TB, K, D, w, h, margin=8):
    R_TC = R_TB @ R_BC
    pts = np.array([[x, y, 0.0] for x in (-H_L, H_L) for y in (-H_W, H_W)])
    Xc = (pts - p_TB) @ R_TC  # rows: R_TCᵀ (X − p)
    if np.any(Xc[:, 2] <= 0.1):
        return False
    px, _ = cv2.projectPoints(Xc.reshape(-1, 1, 3), np.zeros(3), np.zeros(3), K, D)
    px = px.reshape(-1, 2)
    # The distortion polynomial folds back far outside the view: only trust rays near the axis.
    xn = Xc[:, :2] / Xc[:, 2:3]
    if np.any(np.linalg.norm(xn, axis=1) > 0.45):
        return False
    return bool(np.all((px[:, 0] >= margin) & (px[:, 0] <= w - 1 - margin) &
                       (px[:, 1] >= margin) & (px[:, 1] <= h - 1 - margin)))


def pose_looking_at(rng, K, D, w, h, dist, roll, pitch, yaw):
    """Body pose with the target origin `dist` along a random ray, the H wholly in view."""
    R_TB = rot_zyx(roll, pitch, yaw)
    R_TC = R_TB @ R_BC
    Kinv = np.linalg.inv(K)
    for _ in range(200):
        u = np.array([rng.uniform(0.1, 0.9) * w, rng.uniform(0.1, 0.9) * h])
        xn = cv2.undistortPointsIter(u.reshape(1, 1, 2), K, D, None, None,
                                     (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-12)).reshape(2)
        ray_c = np.array([xn[0], xn[1], 1.0])
        p_TB = -R_TC @ (ray_c * dist)  # origin at dist·ray in C
        if h_in_view(R_TB, p_TB, K, D, w, h):
            return R_TB, p_TB
    del Kinv
    ray_c = np.array([0.0, 0.0, 1.0])
    return R_TB, -R_TC @ (ray_c * dist)


def euler_zyx(R):
    pitch = -math.asin(max(-1.0, min(1.0, R[2, 0])))
    roll = math.atan2(R[2, 1], R[2, 2])
    yaw = math.atan2(R[1, 0], R[0, 0])
    return roll, pitch, yaw


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mode", choices=["independent", "smooth", "gaps"], required=True)
    ap.add_argument("--count", type=int, required=True)
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--occluded", action="store_true")
    ap.add_argument("--clutter", type=int, default=10)
    ap.add_argument("--camera", default=os.path.join(os.path.dirname(__file__), "../../../../config/cameras/cam-pelican.toml"))
    ap.add_argument("--supersample", type=int, default=2)
    ap.add_argument("--cache", default=None, help="directory for the cached rays (default: beside --out)")
    a = ap.parse_args()
    if a.count <= 0:
        print("--count: must be positive, got %d" % a.count, file=sys.stderr)
        return 2
    w, h, K, D = load_camera(a.camera)
    rng = np.random.default_rng(a.seed)
    xn = rays(w, h, K, D, a.supersample, a.cache or os.path.dirname(os.path.abspath(a.out)))
    # Poses and times.
    poses, times = [], []
    if a.mode == "independent":
        for i in range(a.count):
            dist = rng.uniform(1.0, 2.6)
            R, p = pose_looking_at(rng, K, D, w, h, dist, math.radians(rng.uniform(-15, 15)),
                                   math.radians(rng.uniform(-15, 15)), rng.uniform(-math.pi, math.pi))
            poses.append((R, p))
            times.append(i * 50_000_000)
    else:
        fps = 30.0
        speed = 0.5 if a.mode == "smooth" else 1.5
        rate = math.radians(25 if a.mode == "smooth" else 120)
        ph = rng.uniform(0, 2 * math.pi, size=8)
        yaw0 = rng.uniform(-math.pi, math.pi)
        t_list = []
        if a.mode == "smooth":
            t_list = [i / fps for i in range(a.count)]
        else:
            t = 0.0
            while len(t_list) < a.count:
                run = int(rng.integers(1, 7))
                for _ in range(run):
                    if len(t_list) < a.count:
                        t_list.append(t)
                        t += 1 / fps
                t += rng.uniform(1.0, 10.0)
        for t in t_list:
            # A flight whose speed and yaw rate peak at `speed`, `rate`.
            dist = 1.8 - 0.75 * math.sin(speed / 0.75 * 0.5 * t + ph[0])
            roll = math.radians(12) * math.sin(0.9 * t + ph[1])
            pitch = math.radians(12) * math.sin(0.7 * t + ph[2])
            yaw = yaw0 + rate * 0.6 * t + 0.4 * rate * math.sin(t + ph[3])
            R_TB = rot_zyx(roll, pitch, yaw)
            R_TC = R_TB @ R_BC
            # The target centre drifts across the view (±35 % of the half field).
            best = None
            for shrink in np.linspace(1.0, 0.0, 11):
                xc = shrink * 0.17 * math.sin(speed / 0.3 * 0.4 * t + ph[4])
                yc = shrink * 0.12 * math.sin(speed / 0.3 * 0.3 * t + ph[5])
                p = -R_TC @ (np.array([xc, yc, 1.0]) * dist)
                if h_in_view(R_TB, p, K, D, w, h):
                    best = p
                    break
            poses.append((R_TB, best if best is not None else -R_TC @ np.array([0, 0, dist])))
            times.append(int(round(t * 1e9)))
    out_dir = os.path.dirname(os.path.abspath(a.out))
    os.makedirs(out_dir, exist_ok=True)
    scene = None
    with open(a.out + ".partial", "wb") as dump, open(a.out + ".ts.csv", "w") as ts, \
            open(a.out + ".truth.csv", "w") as tr, open(a.out + ".meta.csv", "w") as meta:
        ts.write("frame,t_ns\n")
        tr.write("frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg\n")
        meta.write("frame,hidden_share,blur_px,read_noise_dn,jpeg_quality,paint_dn,deck_dn\n")
        for i, ((R, p), t_ns) in enumerate(zip(poses, times)):
            # A new deck and occluders every frame in independent mode, every 30 frames otherwise.
            if scene is None or a.mode == "independent" or i % 30 == 0:
                scene = Scene(rng, a.occluded, a.clutter)
            blur = rng.uniform(0.7, 1.4)
            noise = rng.uniform(2.0, 6.0)
            jpeg = int(rng.integers(60, 96)) if rng.uniform() < 0.5 else 0
            img, frac = render(xn, R, p, scene, a.supersample, rng, blur, noise, jpeg)
            dump.write(img.tobytes())
            ts.write("%d,%d\n" % (i, t_ns))
            roll, pitch, yaw = euler_zyx(R)
            tr.write("%d,%d,%.9f,%.9f,%.9f,%.7f,%.7f,%.7f\n" % (i, t_ns, p[0], p[1], p[2], math.degrees(roll),
                                                             math.degrees(pitch), math.degrees(yaw)))
            meta.write("%d,%.4f,%.3f,%.2f,%d,%.1f,%.1f\n" % (i, frac, blur, noise, jpeg, scene.paint, scene.deck))
    os.replace(a.out + ".partial", a.out)
    print("wrote %s (%d frames %dx%d GREY)" % (a.out, len(poses), w, h))
    return 0


if __name__ == "__main__":
    sys.exit(main())
