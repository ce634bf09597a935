#!/usr/bin/python3
"""Photo-like renders of a folding landing mat (white H and ring on black) for the H detector.

An independent renderer (numpy + OpenCV only, nothing from src/render): it reproduces what real
photographs have and the project's renders lack — JPEG blocks and 4:2:0 chroma bleed (the frame
is rendered in colour, JPEG-encoded, and the detector reads its luma), fabric folds that shift the
paint and shade the mat, worn paint, a paved walkway with joints, people's clothes and bags beside
the pad (white ones too), an illumination gradient and vignetting, soft focus, motion blur, mild
unmodelled barrel distortion, the ring cut by the frame edge and large H's filling the frame.

    tools/render-mat-photos.py OUT_DIR [--count N] [--seed S] [--width 1280 --height 800]

Writes OUT_DIR/mat_NNN.jpg and OUT_DIR/labels.csv:
    file,kind,h_px,cx,cy,x0,y0,x1,y1,tilt_deg,blur,notes
kind: "in-view" (the whole H in view), "cut" (the H partly out of view) or "negative" (no H).
(cx, cy) is the H's centre in pixels, (x0, y0, x1, y1) the box of its 12 vertices. The mat's true
proportions are MAT below; the target files in tests/data/mat/ describe it as a user would.
Same arguments, same bytes (one seeded generator; OpenCV's JPEG encoder is deterministic).
"""
import argparse
import math
import os
import sys

import cv2
import numpy as np

# The mat's true geometry (metres): what a user's target file gets within a few per cent.
MAT = dict(length=0.340, width=0.248, stroke=0.034, crossbar=0.033, ring_outer=0.362,
           ring_width=0.034, mat_radius=0.40)
FX = 900.0  # the "true" focal length; the user's camera file is a nominal pinhole


def h_vertices(m):
    L, W, s, C = m["length"] / 2, m["width"] / 2, m["stroke"], m["crossbar"] / 2
    I = W - s
    return np.array([(-L, -W), (L, -W), (L, -I), (C, -I), (C, I), (L, I), (L, W), (-L, W),
                     (-L, I), (-C, I), (-C, -I), (-L, -I)], dtype=np.float64)


def rot(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


class Scene:
    def __init__(self, rng, m):
        self.m = m
        self.rng = rng
        # Folds: straight lines across the mat (unit normal n, offset d), paint shifted by a step.
        self.folds = []
        for _ in range(rng.integers(0, 4)):
            a = rng.uniform(0, math.pi)
            self.folds.append((np.array([math.cos(a), math.sin(a)]), rng.uniform(-0.3, 0.3),
                               rng.uniform(-0.004, 0.004), rng.uniform(0.004, 0.012),
                               rng.uniform(-25, 25)))
        # Clutter beside the pad: people's clothes, bags (some white), tiles.
        self.objects = []
        for _ in range(rng.integers(2, 7)):
            ang = rng.uniform(0, 2 * math.pi)
            r = rng.uniform(m["mat_radius"] + 0.15, 1.6)
            colour = rng.choice([(230, 230, 235), (40, 40, 160), (30, 90, 30), (200, 60, 40),
                                 (20, 20, 20), (240, 240, 240), (180, 150, 90)])
            self.objects.append((np.array([r * math.cos(ang), r * math.sin(ang)]),
                                 rng.uniform(0.08, 0.35), rng.uniform(0.05, 0.25),
                                 rng.uniform(0, math.pi), np.array(colour, dtype=np.float64)))
        self.wear = rng.uniform(0.0, 0.25)
        self.paint = rng.uniform(185, 235)
        self.black = rng.uniform(18, 40)
        self.pave = rng.uniform(95, 150)
        self.tile = rng.uniform(0.25, 0.45)
        self.tile_rot = rng.uniform(0, math.pi / 2)
        self.phase = rng.uniform(0, 100, size=6)

    def shade(self, x, y):
        """RGB (float, 0-255) of the ground at plane points (x, y) in metres."""
        m = self.m
        n = x.shape
        rgb = np.empty(n + (3,))
        r = np.hypot(x, y)
        # Pavement: tiles with dark joints, a little colour, low-frequency mottling.
        c, s = math.cos(self.tile_rot), math.sin(self.tile_rot)
        u, v = (c * x + s * y) / self.tile, (-s * x + c * y) / self.tile
        ju = np.abs(u - np.round(u)) * self.tile
        jv = np.abs(v - np.round(v)) * self.tile
        joint = np.minimum(ju, jv) < 0.006
        mott = (np.sin(7.1 * x + self.phase[0]) * np.sin(5.3 * y + self.phase[1]) +
                0.5 * np.sin(23.0 * x + 17.0 * y + self.phase[2]))
        g = self.pave + 12 * mott - 45 * joint
        rgb[..., 0], rgb[..., 1], rgb[..., 2] = g * 1.04, g, g * 0.93
        for (p, a, b, ang, col) in self.objects:
            ca, sa = math.cos(ang), math.sin(ang)
            du, dv = (x - p[0]) * ca + (y - p[1]) * sa, -(x - p[0]) * sa + (y - p[1]) * ca
            inside = (du / a) ** 2 + (dv / b) ** 2 <= 1 if b < a else (np.abs(du) <= a) & (
                np.abs(dv) <= b)
            rgb[inside] = col * (0.9 + 0.1 * np.sin(40 * du[inside]))[..., None]
        # Mat: black fabric, folds shade it and shift the paint.
        on_mat = r <= m["mat_radius"]
        xs, ys = x.copy(), y.copy()
        fold_shade = np.zeros(n)
        for (nv, d, shift, width, shade) in self.folds:
            t = nv[0] * x + nv[1] * y - d
            step = 0.5 * (1 + np.tanh(t / (0.3 * width)))
            xs += shift * step * nv[0]
            ys += shift * step * nv[1]
            fold_shade += shade * np.exp(-(t / width) ** 2)
        weave = 4 * np.sin(900 * x) * np.sin(900 * y)
        mat = self.black + weave + fold_shade
        L, W, s, C = m["length"] / 2, m["width"] / 2, m["stroke"], m["crossbar"] / 2
        I = W - s
        ax, ay = np.abs(xs), np.abs(ys)
        h = ((ax <= L) & (ay >= I) & (ay <= W)) | ((ax <= C) & (ay <= I))
        rs = np.hypot(xs, ys)
        ring = (rs <= m["ring_outer"]) & (rs >= m["ring_outer"] - m["ring_width"])
        paint = h | ring
        wear = 1 - self.wear * np.clip(np.sin(61 * xs + self.phase[3]) *
                                       np.sin(47 * ys + self.phase[4]) +
                                       np.sin(13 * xs - 11 * ys), 0, 2) / 2
        val = np.where(paint, self.paint * wear + fold_shade, mat)
        for k in range(3):
            rgb[..., k] = np.where(on_mat, val, rgb[..., k])
        return rgb


def render(rng, args, kind):
    W, H = args.width, args.height
    m = MAT
    scene = Scene(rng, m)
    # Pose: camera straight down (a few degrees off), sometimes tilted up to 40°.
    tilt = rng.uniform(0, 6) if rng.uniform() < 0.8 else rng.uniform(10, 40)
    tilt_dir = rng.uniform(0, 2 * math.pi)
    yaw = rng.uniform(-math.pi, math.pi)
    R_CT = rot(math.radians(tilt) * math.cos(tilt_dir), math.radians(tilt) * math.sin(tilt_dir),
               yaw)
    # H size in pixels, log-uniform over 31..550 px (its longer side as the camera sees it).
    h_px = math.exp(rng.uniform(math.log(31), math.log(550)))
    z = FX * m["length"] / h_px
    K = np.array([[FX, 0, (W - 1) / 2], [0, FX, (H - 1) / 2], [0, 0, 1]])
    verts = h_vertices(m)
    for _ in range(200):
        # The H's centre somewhere in view (cut: near an edge).
        if kind == "cut":
            u = rng.choice([rng.uniform(-0.1, 0.05) * W, rng.uniform(0.95, 1.1) * W])
            v = rng.uniform(0, H)
            if rng.uniform() < 0.5:
                u, v = rng.uniform(0, W), rng.choice([-0.1 * H, 1.05 * H])
        else:
            u, v = rng.uniform(0, W), rng.uniform(0, H)
        t = z * np.linalg.inv(K) @ np.array([u, v, 1.0])
        if kind == "negative":
            t = t + R_CT @ np.array([0, 0, 0.0])
            t[0] += rng.choice([-1, 1]) * (2.5 * z * W / FX)
        P = (R_CT @ np.c_[verts, np.zeros(12)].T).T + t
        if np.any(P[:, 2] <= 0.05):
            continue
        px = (K @ P.T).T
        px = px[:, :2] / px[:, 2:]
        inside = np.all((px[:, 0] >= 2) & (px[:, 0] <= W - 3) & (px[:, 1] >= 2) &
                        (px[:, 1] <= H - 3))
        if kind == "in-view" and inside:
            break
        if kind == "cut" and not inside and np.any((px[:, 0] > 0) & (px[:, 0] < W) &
                                                   (px[:, 1] > 0) & (px[:, 1] < H)):
            break
        if kind == "negative":
            break
    # Render at 2x and area-downsample (anti-aliasing); mild barrel distortion on some frames.
    k1 = rng.uniform(-0.06, 0.0) if rng.uniform() < 0.5 else 0.0
    ss = 2
    gu, gv = np.meshgrid((np.arange(W * ss) + 0.5) / ss - 0.5, (np.arange(H * ss) + 0.5) / ss - 0.5)
    xn, yn = (gu - K[0, 2]) / FX, (gv - K[1, 2]) / FX
    if k1 != 0.0:  # undo the lens: the pixel sees the ideal ray of its undistorted position
        r2 = xn * xn + yn * yn
        f = 1 + k1 * r2
        xn, yn = xn / f, yn / f
    # Ray (xn, yn, 1) meets the plane z_T = 0: solve in T.
    Rt = R_CT.T
    d = np.stack([xn, yn, np.ones_like(xn)], axis=-1) @ Rt.T  # directions in T
    o = -Rt @ t                                                 # camera centre in T
    lam = -o[2] / d[..., 2]
    X, Y = o[0] + lam * d[..., 0], o[1] + lam * d[..., 1]
    img = scene.shade(X, Y)
    img[lam <= 0] = 90
    img = cv2.resize(img, (W, H), interpolation=cv2.INTER_AREA)
    # Light: gradient and vignetting.
    gx, gy = np.meshgrid(np.linspace(-1, 1, W), np.linspace(-1, 1, H))
    a = rng.uniform(0, 2 * math.pi)
    light = (1 + rng.uniform(0.0, 0.35) * (math.cos(a) * gx + math.sin(a) * gy)) * (
        1 - rng.uniform(0.0, 0.3) * (gx * gx + gy * gy) / 2)
    img *= light[..., None]
    # Optics: soft focus, sometimes 3 px of motion blur.
    sigma = rng.uniform(0.4, 1.6)
    img = cv2.GaussianBlur(img, (0, 0), sigma)
    blur = "soft %.1f" % sigma
    if rng.uniform() < 0.25:
        ang = rng.uniform(0, math.pi)
        kern = np.zeros((7, 7))
        for s in np.linspace(-1.5, 1.5, 13):
            kern[int(round(3 + s * math.sin(ang))), int(round(3 + s * math.cos(ang)))] += 1
        img = cv2.filter2D(img, -1, kern / kern.sum())
        blur += " motion 3"
    img += rng.normal(0, rng.uniform(1.5, 4.0), img.shape)
    bgr = np.clip(img[..., ::-1], 0, 255).astype(np.uint8)
    q = int(rng.integers(55, 92))
    ok, jpg = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, q])
    assert ok
    P = (R_CT @ np.c_[verts, np.zeros(12)].T).T + t
    pd = (K @ P.T).T
    pd = pd[:, :2] / pd[:, 2:]
    c = K @ t
    c = c[:2] / c[2]
    if k1 != 0.0:  # the truth through the same lens
        def dist(p):
            xn_, yn_ = (p[..., 0] - K[0, 2]) / FX, (p[..., 1] - K[1, 2]) / FX
            # invert x_d / (1 + k1 r_d^2) = x_u by fixed point
            xd, yd = xn_.copy(), yn_.copy()
            for _ in range(20):
                f_ = 1 + k1 * (xd * xd + yd * yd)
                xd, yd = xn_ * f_, yn_ * f_
            return np.stack([xd * FX + K[0, 2], yd * FX + K[1, 2]], axis=-1)
        pd = dist(pd)
        c = dist(c[None, :])[0]
    notes = "q%d k1 %.3f" % (q, k1)
    if scene.folds:
        notes += " folds %d" % len(scene.folds)
    return jpg.tobytes(), dict(kind=kind, h_px=h_px, c=c, box=(pd.min(0), pd.max(0)), tilt=tilt,
                               blur=blur, notes=notes)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out_dir")
    ap.add_argument("--count", type=int, default=24)
    ap.add_argument("--cut", type=int, default=3)
    ap.add_argument("--negatives", type=int, default=3)
    ap.add_argument("--seed", type=int, default=19)
    ap.add_argument("--width", type=int, default=1280)
    ap.add_argument("--height", type=int, default=800)
    args = ap.parse_args()
    if args.count < 0 or args.cut < 0 or args.negatives < 0:
        sys.exit("--count, --cut and --negatives must not be negative")
    os.makedirs(args.out_dir, exist_ok=True)
    rng = np.random.default_rng(args.seed)
    rows = ["file,kind,h_px,cx,cy,x0,y0,x1,y1,tilt_deg,blur,notes"]
    kinds = ["in-view"] * args.count + ["cut"] * args.cut + ["negative"] * args.negatives
    for i, kind in enumerate(kinds):
        data, lab = render(rng, args, kind)
        name = "mat_%03d.jpg" % i
        with open(os.path.join(args.out_dir, name), "wb") as f:
            f.write(data)
        (x0, y0), (x1, y1) = lab["box"]
        rows.append("%s,%s,%.1f,%.2f,%.2f,%.1f,%.1f,%.1f,%.1f,%.1f,%s,%s" % (
            name, kind, lab["h_px"], lab["c"][0], lab["c"][1], x0, y0, x1, y1, lab["tilt"],
            lab["blur"], lab["notes"]))
    with open(os.path.join(args.out_dir, "labels.csv"), "w") as f:
        f.write("\n".join(rows) + "\n")
    print("wrote %d images and labels.csv to %s" % (len(kinds), args.out_dir))


if __name__ == "__main__":
    main()
