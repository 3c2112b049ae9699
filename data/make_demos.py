"""Make the bundled demonstrations in data/demos (deterministic).

Each demo is a parametric or spline curve, given a small smooth hand wobble, drawn with a pen
speed that slows down in tight turns (about 2-6 cm/s) and resampled to dt = 0.05 s through
``p2a.datasets.demos.resample``. Coordinates are metres on a 20 cm board centred at the origin.

    python data/make_demos.py            # writes data/demos/*.csv
    python data/make_demos.py --plot x.png   # also draws them
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.ndimage import gaussian_filter1d

from p2a.datasets.demos import DEFAULT_DT, DEMO_DIR, resample, save_trajectory

DENSE_STEP = 2e-4  # m, arc-length spacing of the dense curve
V_MAX, V_MIN, V_TOP = 0.06, 0.02, 0.055  # m/s
TURN = 0.018  # m: v = V_TOP / (1 + TURN * curvature)


def spline(points, n: int = 4000) -> np.ndarray:
    """Smooth curve through control points (chord-length parametrised cubic spline)."""
    p = np.asarray(points, dtype=float)
    u = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    cs = CubicSpline(u, p, bc_type="natural")
    return cs(np.linspace(0.0, u[-1], n))


def treble_clef() -> np.ndarray:
    """Spiral core, out round the body, up into the top loop, down the stem, curled tail."""
    # fmt: off
    ctrl = [
        (0.25, 0.55), (-0.45, 0.35), (-0.55, -0.55), (0.35, -1.15), (1.35, -0.45),
        (1.25, 0.95), (-0.15, 1.75), (-1.75, 1.05), (-2.35, -0.6), (-1.45, -2.25),
        (0.55, -2.55), (2.05, -1.5), (2.35, 0.45), (1.6, 2.1), (0.35, 3.5),
        (-0.55, 4.9), (-0.7, 6.4), (-0.05, 7.55), (0.85, 7.2), (0.85, 5.7),
        (0.45, 3.6), (0.2, 1.1), (0.05, -1.6), (-0.05, -4.0), (-0.4, -5.35),
        (-1.15, -5.85), (-1.9, -5.5), (-2.0, -4.75), (-1.45, -4.45),
    ]
    # fmt: on
    return fit(spline(ctrl), 0.17)


def alpha() -> np.ndarray:
    """Greek alpha: from the upper-right tail round the bowl to the lower-right tail."""
    t = np.linspace(1.3, -1.36, 3000)
    x = t**2 - 1.0
    y = 0.8 * t * (t**2 - 1.0) + 0.08 * x
    return fit(np.column_stack([x, y]), 0.13)


def letter_s() -> np.ndarray:
    """Letter s: top-right, round the upper bowl leftwards, across, round the lower bowl."""
    a1 = np.linspace(np.radians(35), np.radians(270), 1500)
    upper = np.column_stack([np.cos(a1), 1.0 + np.sin(a1)])
    a2 = np.linspace(np.radians(90), np.radians(-145), 1500)
    lower = np.column_stack([1.1 * np.cos(a2), -1.1 + 1.1 * np.sin(a2)])
    pts = np.vstack([upper, lower[1:]])
    pts[:, 0] *= 0.8
    pts[:, 0] += 0.12 * pts[:, 1]  # a slight italic slant
    return fit(pts, 0.15)


def spiral() -> np.ndarray:
    """Archimedean spiral, outwards, about 2.4 turns."""
    th = np.linspace(0.0, 2.4 * 2 * np.pi, 4000)
    r = 0.12 + th / (2 * np.pi)
    return fit(np.column_stack([r * np.cos(th), r * np.sin(th)]), 0.16)


def figure_eight() -> np.ndarray:
    """Lemniscate of Gerono from the crossing; ends just short of the start."""
    t = np.linspace(0.0, 1.93 * np.pi, 4000)
    x = np.sin(t)
    y = 0.7 * np.sin(t) * np.cos(t)
    return fit(np.column_stack([x, y + 0.03 * t / np.pi]), 0.17)


def heart() -> np.ndarray:
    """Heart from just right of the top cusp, clockwise, ending short of the start."""
    t = np.linspace(0.1, 2 * np.pi - 0.35, 4000)
    x = 16 * np.sin(t) ** 3
    y = 13 * np.cos(t) - 5 * np.cos(2 * t) - 2 * np.cos(3 * t) - np.cos(4 * t)
    return fit(np.column_stack([x, y]), 0.15)


DEMOS = {
    "treble_clef": treble_clef,
    "alpha": alpha,
    "s": letter_s,
    "spiral": spiral,
    "figure_eight": figure_eight,
    "heart": heart,
}


def fit(pts: np.ndarray, size: float) -> np.ndarray:
    """Scale so the larger bounding-box side is ``size`` metres, centred at the origin."""
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return (pts - (lo + hi) / 2) * (size / float(np.max(hi - lo)))


def hand_drawn(curve: np.ndarray, seed: int) -> np.ndarray:
    """Add a smooth wobble, choose a pen speed per point, and resample to dt."""
    rng = np.random.default_rng(seed)
    dense = resample(curve, pen_speed=DENSE_STEP / DEFAULT_DT)  # uniform arc length
    s = DENSE_STEP * np.arange(len(dense))
    tangent = np.gradient(dense, DENSE_STEP, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    wobble = np.zeros(len(dense))
    for _ in range(4):  # a few slow sinusoids, well under a millimetre
        wavelength = rng.uniform(0.03, 0.12)
        wobble += (
            rng.uniform(0.1, 0.25)
            * 1e-3
            * np.sin(2 * np.pi * s / wavelength + rng.uniform(0, 2 * np.pi))
        )
    dense = dense + normal * wobble[:, None]

    d1 = np.gradient(dense, DENSE_STEP, axis=0)
    d2 = np.gradient(d1, DENSE_STEP, axis=0)
    curv = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.linalg.norm(d1, axis=1) ** 3
    curv = gaussian_filter1d(curv, sigma=0.006 / DENSE_STEP, mode="nearest")
    speed = V_TOP / (1.0 + TURN * curv)
    speed *= 1.0 + 0.12 * np.sin(2 * np.pi * s / rng.uniform(0.15, 0.3) + rng.uniform(0, 6))
    speed *= 0.7 + 0.3 * np.clip(s / 0.01, 0.0, 1.0)  # quick start: 70 % speed at once
    speed = np.clip(speed, V_MIN, V_MAX)
    mid = 0.5 * (speed[1:] + speed[:-1])
    seg = np.linalg.norm(np.diff(dense, axis=0), axis=1)
    times = np.concatenate([[0.0], np.cumsum(seg / mid)])
    return resample(dense, times=times, dt=DEFAULT_DT)


def make_all() -> dict[str, np.ndarray]:
    return {name: hand_drawn(fn(), seed) for seed, (name, fn) in enumerate(DEMOS.items())}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=DEMO_DIR)
    ap.add_argument("--plot", type=Path, default=None, help="also save a PNG of all demos")
    args = ap.parse_args()
    demos = make_all()
    for name, traj in demos.items():
        save_trajectory(args.out / f"{name}.csv", traj, dt=DEFAULT_DT, decimals=6)
        v = np.linalg.norm(np.diff(traj, axis=0), axis=1) / DEFAULT_DT
        print(
            f"{name:13s} T={len(traj):3d}  speed {100 * v.min():.1f}-{100 * v.max():.1f} cm/s "
            f"(mean {100 * v.mean():.1f})  extent {np.ptp(traj, axis=0).round(3)} m"
        )
    if args.plot is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 3, figsize=(9, 6))
        for ax, (name, traj) in zip(axes.flat, demos.items(), strict=True):
            ax.plot(traj[:, 0], traj[:, 1], ".-", ms=2, lw=0.8)
            ax.plot(*traj[0], "go")
            ax.plot(*traj[-1], "rs")
            ax.set(title=name, xlim=(-0.1, 0.1), ylim=(-0.1, 0.1), aspect="equal")
        fig.tight_layout()
        fig.savefig(args.plot, dpi=90)


if __name__ == "__main__":
    main()
