#!/usr/bin/python3
"""An independent renderer of the moire target MT-1 for cam-moire (issue 18), written from
docs/SPEC.md (SPEC §1-§3, §5) and not from src/render: the project's estimator is tuned on
src/render, and a shared bias would hide there.

Model (own choices, not src/render's):
  * per sub-pixel (S x S per pixel) a ray through OpenCV's own undistortPointsIter, camera at
    the CG looking down (SPEC §1 mount), intersected with the board at z = 0;
  * rulings: the top ruling at s, Snell refraction into the acrylic (n, d from SPEC §3), the
    bottom ruling at s + Δ; the pair's transmission is the pulse train of width
    w = 1/2 - |φ - round φ| (φ = Δ/λ) written as its Fourier series, each carrier harmonic
    attenuated by the Gaussian lens MTF at its own image frequency (the optics act before the
    pixel integrates); the slow part (the moiré itself, w) and everything else (lights, board,
    floor) are blurred in image space at sub-pixel resolution, then the S x S sub-pixels are
    averaged (the pixel's area integral);
  * lights: red discs, radiance (1.6, 0.05, 0.05) relative to the backlight, a Gaussian
    hotspot of their own brightness at an offset (hard profile: hotspots that clip all three
    channels to white, so the redness of the core collapses);
  * backlight: uniform, or (hard) a linear gradient plus a smooth bright blob;
  * sensor: shot noise (full well 6000 e- at 255), read noise (5 DN; hard 8 DN), gamma 2.2,
    8 bit, BT.601 limited-range YUYV with chroma from the pair's mean (SPEC §5).

Outputs a raw YUYV dump with FILE.ts.csv and FILE.truth.csv (replay reads both).

  tools/mt1-render.py poses --count 360 --seed 5 --out-dir DIR [--profile hard]
  tools/mt1-render.py gaps  --count 40  --seed 6 --out-dir DIR
  tools/mt1-render.py smooth --count 300 --seed 7 --out-dir DIR [--profile hard]

Needs python3-numpy and python3-opencv (Debian).
"""
import argparse
import math
import os
import sys

import cv2
import numpy as np

W, H = 640, 480
FX = FY = 600.0
CX, CY = 319.5, 239.5
DIST = np.array([-0.25, 0.08, 0.0005, -0.0003, 0.0])
K = np.array([[FX, 0, CX], [0, FY, CY], [0, 0, 1.0]])
GAP, INDEX = 0.012, 1.49
BOARD = 0.13
LIGHTS = np.array([[0.12, -0.07], [0.12, -0.12], [0.12, 0.12], [-0.12, 0.12], [-0.12, -0.12]])
LIGHT_R = 0.005
# name, wavelength, axis (0 = x, 1 = y), x range, y range, start
WINDOWS = [
    (0.0010, 0, (-0.10, 0.10), (-0.10, -0.07), -0.10),
    (0.0020, 0, (-0.10, 0.10), (0.07, 0.10), -0.10),
    (0.0010, 1, (0.07, 0.10), (-0.065, 0.065), -0.065),
    (0.0020, 1, (-0.10, -0.07), (-0.065, 0.065), -0.065),
]
R_BC = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])  # SPEC §1: x_B = -y_C, y_B = x_C
PSF_SIGMA_PX = 1.1
FULL_WELL = 6000.0
GAMMA = 2.2


def rot_zyx(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


class Rays:
    """Undistorted normalised rays of every sub-pixel centre, computed once."""

    def __init__(self, s):
        self.s = s
        cache = f"/tmp/mt1-render-rays-{s}.npy"
        if os.path.exists(cache):
            self.n = np.load(cache)
        else:
            off = (np.arange(s) + 0.5) / s - 0.5
            u = (np.arange(W)[None, :, None] + off[None, None, :]).repeat(H, 0)
            v = (np.arange(H)[:, None, None] + off[None, None, :]).repeat(W, 1)
            uu = np.repeat(u[:, :, None, :], s, 2)  # H, W, s(v), s(u)
            vv = np.repeat(v[:, :, :, None], s, 3)
            pts = np.stack([uu.ravel(), vv.ravel()], 1).astype(np.float64).reshape(-1, 1, 2)
            crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 50, 1e-12)
            und = cv2.undistortPointsIter(pts, K, DIST, None, None, crit).reshape(H, W, s, s, 2)
            # Sub-pixel image layout: (H*s, W*s).
            self.n = und.transpose(0, 2, 1, 3, 4).reshape(H * s, W * s, 2)
            np.save(cache, self.n)


def project(points_t, r_tc, c):
    """Distorted pixels of target points (N x 3) for camera rotation r_tc and position c."""
    r_ct = r_tc.T
    rvec, _ = cv2.Rodrigues(r_ct)
    tvec = -r_ct @ c
    px, _ = cv2.projectPoints(points_t.reshape(-1, 1, 3), rvec, tvec, K, DIST)
    pc = (r_ct @ points_t.T).T + tvec
    return px.reshape(-1, 2), pc[:, 2]


def lights_in_view(r_tb, p, margin):
    r_tc = r_tb @ R_BC
    pts = np.c_[LIGHTS, np.zeros(5)]
    px, z = project(pts, r_tc, p)
    return bool(np.all(z > 0) and np.all(px[:, 0] > margin) and np.all(px[:, 0] < W - 1 - margin)
                and np.all(px[:, 1] > margin) and np.all(px[:, 1] < H - 1 - margin))


def render(rays, r_tb, p, rng, profile, lights_look, backlight_look):
    s = rays.s
    r_tc = r_tb @ R_BC
    n = rays.n
    d = np.empty(n.shape[:2] + (3,))
    for i in range(3):
        d[..., i] = r_tc[i, 0] * n[..., 0] + r_tc[i, 1] * n[..., 1] + r_tc[i, 2]
    t = -p[2] / d[..., 2]
    x = p[0] + t * d[..., 0]
    y = p[1] + t * d[..., 1]
    # Floor: a dim grey texture (no red), far below; the board: black.
    base = np.full(x.shape, 0.18)
    on_board = (np.abs(x) <= BOARD) & (np.abs(y) <= BOARD)
    base[on_board] = 0.02
    rgb_slow = np.repeat(base[..., None], 3, 2)
    fast = np.zeros(x.shape)
    # Backlight radiance at a board point.
    bl = np.ones(x.shape)
    if profile == "hard":
        gx, gy, amp, bx, by, br = backlight_look
        bl = 1.0 + gx * x / BOARD + gy * y / BOARD + amp * np.exp(
            -((x - bx) ** 2 + (y - by) ** 2) / (2 * br * br))
    two_pi2s2 = 2 * math.pi ** 2 * PSF_SIGMA_PX ** 2
    for lam, ax, xr, yr, s0 in WINDOWS:
        m_full = (x >= xr[0]) & (x <= xr[1]) & (y >= yr[0]) & (y <= yr[1])
        rows = np.nonzero(m_full.any(axis=1))[0]
        cols = np.nonzero(m_full.any(axis=0))[0]
        if rows.size == 0:
            continue
        sl = (slice(max(0, rows[0] - 1), rows[-1] + 2), slice(max(0, cols[0] - 1), cols[-1] + 2))
        m = m_full[sl]
        dd = d[sl]
        hd = np.hypot(dd[..., 0], dd[..., 1])
        sin_acr = hd / np.linalg.norm(dd, axis=2) / INDEX
        tan_acr = sin_acr / np.sqrt(1 - sin_acr ** 2)
        sc = (x if ax == 0 else y)[sl]
        ds = GAP * tan_acr * dd[..., ax] / np.where(hd > 0, hd, 1)
        phi = ds / lam  # bottom ruling's apparent shift in periods
        pw = phi - np.floor(phi + 0.5)
        wdt = 0.5 - np.abs(pw)  # pulse width: the moiré (mean transmission)
        u = (sc - s0) / lam
        # Image frequency of u in cycles per pixel (gradient over the sub-pixel grid × s).
        gu_y, gu_x = np.gradient(u)
        f = np.hypot(gu_x, gu_y) * s
        # Transmission: the top ruling is clear where cos(2πu) >= 0, i.e. u in [-1/4, 1/4] + k;
        # the bottom one where u + φ is; their overlap is a pulse of width w centred at
        # c = -pw/2: w + Σ 2 sin(πkw)/(πk) cos(2πk(u - c)), each carrier harmonic attenuated by
        # the lens MTF at its own image frequency.
        osc = np.zeros(u.shape)
        c = -0.5 * pw
        for k in range(1, 8):
            att = np.exp(-two_pi2s2 * (k * f) ** 2)
            if att.max() < 1e-5:
                break
            osc += (2 * np.sin(math.pi * k * wdt) / (math.pi * k)) * np.cos(
                2 * math.pi * k * (u - c)) * att
        blc = bl[sl]
        for ch in range(3):
            v = rgb_slow[..., ch][sl]
            v[m] = (wdt * blc)[m]
        fv = fast[sl]
        fv[m] = (osc * blc)[m]
    # Lights on top (their disc hides any ruling below: they sit at the board's corners anyway).
    for i, (lx, ly) in enumerate(LIGHTS):
        near = (np.abs(x - lx) <= LIGHT_R) & (np.abs(y - ly) <= LIGHT_R)
        rows = np.nonzero(near.any(axis=1))[0]
        cols = np.nonzero(near.any(axis=0))[0]
        if rows.size == 0:
            continue
        sl = (slice(rows[0], rows[-1] + 1), slice(cols[0], cols[-1] + 1))
        dx, dy = x[sl] - lx, y[sl] - ly
        m = dx * dx + dy * dy <= LIGHT_R * LIGHT_R
        gain, hx, hy, hs, hamp = lights_look[i]
        hot = hamp * np.exp(-((dx[m] - hx) ** 2 + (dy[m] - hy) ** 2) / (2 * hs * hs))
        gb = 1.4 * hot if profile == "hard" else 0.3 * hot
        for ch, val in enumerate([gain * (1.6 + 3.0 * hot), gain * (0.05 + gb),
                                  gain * (0.05 + gb)]):
            v = rgb_slow[..., ch][sl]
            v[m] = val
        fv = fast[sl]
        fv[m] = 0.0
    # Optics: slow content blurred in image space; the carrier already carries its MTF.
    sig = PSF_SIGMA_PX * s
    img = np.empty(rgb_slow.shape)
    for ch in range(3):
        img[..., ch] = cv2.GaussianBlur(rgb_slow[..., ch], (0, 0), sig) + fast
    # Pixel integration: mean of the s x s sub-pixels.
    img = img.reshape(H, s, W, s, 3).mean(axis=(1, 3))
    # Sensor: exposure so the clear backlight (mean 0.5 transmission peak) sits near 200 DN.
    expo = 0.62 if profile != "hard" else 0.55
    lin = np.clip(img * expo, 0, None)
    e = lin * FULL_WELL
    e = e + rng.normal(0, 1, e.shape) * np.sqrt(np.maximum(e, 0))
    lin = e / FULL_WELL
    enc = np.clip(lin, 0, 1) ** (1 / GAMMA) * 255.0
    read = 5.0 if profile != "hard" else 8.0
    enc = enc + rng.normal(0, read, enc.shape)
    rgb8 = np.clip(np.round(enc), 0, 255) / 255.0
    r, g, b = rgb8[..., 0], rgb8[..., 1], rgb8[..., 2]
    yy = 16 + 65.481 * r + 128.553 * g + 24.966 * b
    cb = 128 - 37.797 * r - 74.203 * g + 112.0 * b
    cr = 128 + 112.0 * r - 93.786 * g - 18.214 * b
    cb2 = 0.5 * (cb[:, 0::2] + cb[:, 1::2])
    cr2 = 0.5 * (cr[:, 0::2] + cr[:, 1::2])
    out = np.empty((H, W // 2, 4), np.uint8)
    out[..., 0] = np.clip(np.round(yy[:, 0::2]), 0, 255)
    out[..., 1] = np.clip(np.round(cb2), 0, 255)
    out[..., 2] = np.clip(np.round(yy[:, 1::2]), 0, 255)
    out[..., 3] = np.clip(np.round(cr2), 0, 255)
    return out.tobytes()


def random_pose(rng, tilt_deg, lo, hi, margin=12.0):
    while True:
        h = rng.uniform(lo, hi)
        roll, pitch = np.radians(rng.uniform(-tilt_deg, tilt_deg, 2))
        yaw = np.radians(rng.uniform(-180, 180))
        lat = 0.45 * h
        p = np.array([rng.uniform(-lat, lat), rng.uniform(-lat, lat), -h])
        r = rot_zyx(roll, pitch, yaw)
        if lights_in_view(r, p, margin):
            return p, (roll, pitch, yaw)


def looks(rng, profile):
    lights = []
    for _ in range(5):
        off = rng.uniform(0, 1.2e-3)
        ang = rng.uniform(0, 2 * math.pi)
        if profile == "hard":
            lights.append((rng.uniform(0.7, 1.3), off * math.cos(ang), off * math.sin(ang),
                           rng.uniform(1.2e-3, 2.5e-3), rng.uniform(0.6, 1.5)))
        else:
            lights.append((rng.uniform(0.7, 1.3), off * math.cos(ang), off * math.sin(ang),
                           rng.uniform(1.5e-3, 3e-3), rng.uniform(0.0, 0.4)))
    back = (rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(0.2, 0.6),
            rng.uniform(-0.08, 0.08), rng.uniform(-0.08, 0.08), rng.uniform(0.03, 0.07))
    return lights, back


def smooth_pose(t, profile):
    # A slow hover drifting over the target: ±3 cm, ±3°, yaw wandering, 0.45-0.6 m.
    h = 0.52 + 0.07 * math.sin(0.4 * t)
    p = np.array([0.03 * math.sin(0.7 * t), 0.025 * math.sin(0.5 * t + 1.0), -h])
    return p, (math.radians(3 * math.sin(1.1 * t)), math.radians(-2.5 * math.sin(0.9 * t + 0.3)),
               math.radians(40 + 20 * math.sin(0.2 * t)))


def fast_pose(t):
    # A fast flight (peaks ~0.9 m/s, 25°/s) over the target, 0.35-0.8 m.
    h = 0.575 + 0.2 * math.sin(0.31 * t)
    p = np.array([0.12 * h * math.sin(1.9 * t), 0.12 * h * math.sin(1.3 * t + 0.7), -h])
    return p, (math.radians(12 * math.sin(0.8 * t)), math.radians(-12 * math.sin(0.6 * t + 1.1)),
               math.radians(70 * math.sin(0.35 * t)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenario", choices=["poses", "gaps", "smooth"])
    ap.add_argument("--count", type=int, default=60)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--profile", choices=["clean", "hard"], default="clean")
    ap.add_argument("--supersample", type=int, default=3)
    a = ap.parse_args()
    if a.count <= 0:
        sys.exit("--count must be positive")
    rng = np.random.default_rng(a.seed)
    rays = Rays(a.supersample)
    os.makedirs(a.out_dir, exist_ok=True)
    stem = os.path.join(a.out_dir, f"{a.scenario}-{a.profile}-{a.seed}")
    frames, ts, truth = [], [], []
    period = 1.0 / 30.0
    t_next = 0.0
    run_left = 0
    lights_look, back_look = looks(rng, a.profile)
    for i in range(a.count):
        if a.scenario == "poses":
            tilt = 5.0 if i % 2 == 0 else 30.0
            band = [(0.30, 0.51), (0.51, 0.66), (0.66, 0.90)][(i // 2) % 3]
            p, rpy = random_pose(rng, tilt, *band)
            lights_look, back_look = looks(rng, a.profile)
            t = i * period
        elif a.scenario == "gaps":
            if run_left == 0:
                run_left = int(rng.integers(1, 7))
                t_next += rng.uniform(1.0, 10.0)
            t = t_next
            t_next += period
            run_left -= 1
            p, rpy = fast_pose(t)
            if not lights_in_view(rot_zyx(*rpy), p, 6.0):
                run_left = 0
                continue
        else:
            t = i * period
            p, rpy = smooth_pose(t, a.profile)
        r_tb = rot_zyx(*rpy)
        frames.append(render(rays, r_tb, p, rng, a.profile, lights_look, back_look))
        k = len(frames) - 1
        ts.append(f"{k},{int(round(t * 1e9))}")
        truth.append(f"{k},{int(round(t * 1e9))},{p[0]:.9f},{p[1]:.9f},{p[2]:.9f},"
                     f"{math.degrees(rpy[0]):.9f},{math.degrees(rpy[1]):.9f},"
                     f"{math.degrees(rpy[2]):.9f}")
        print(f"\r{stem}: {k + 1}/{a.count}", end="", file=sys.stderr)
    print(file=sys.stderr)
    with open(stem + ".yuyv", "wb") as f:
        for fr in frames:
            f.write(fr)
    with open(stem + ".yuyv.ts.csv", "w") as f:
        f.write("frame,t_ns\n" + "\n".join(ts) + "\n")
    with open(stem + ".yuyv.truth.csv", "w") as f:
        f.write("frame,t_ns,x_m,y_m,z_m,roll_deg,pitch_deg,yaw_deg\n" + "\n".join(truth) + "\n")
    print(f"wrote {stem}.yuyv ({len(frames)} frames) and its .ts.csv, .truth.csv")


if __name__ == "__main__":
    main()
