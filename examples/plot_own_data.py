"""
Your own data: a tablet's pen strokes, in pixels, at 100 Hz
===========================================================

A tablet gives pen samples in pixels (y pointing down) at about 100 Hz, with uneven
timestamps and the odd repeated or backward one. Here such a recording of one stroke is
written as a CSV ``t,x,y`` and loaded with :func:`~p2a.datasets.demos.load_trajectory` at a
fixed rate (``rate=50``: the stroke lasts 3 s, and at the default 20 Hz it would be only 61
samples). A *redrawing* of it (slower, moved, turned, bigger, a little wobbly, stopped at 40 %)
is recorded the same way, loaded at the same rate, and completed. Units and the y axis's
direction need no conversion: GeoGP is invariant to scale, and demonstration and prompt share
the tablet's axes.
"""

import tempfile
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from p2a import GeoGP, Similarity
from p2a.datasets.demos import load_demo, load_trajectory
from p2a.metrics import shape_error

RATE = 50            # samples per second, for the demonstration and the prompt alike
PIXELS_PER_M = 2000  # the 20 cm board as 400 pixels
rng = np.random.default_rng(0)


def pen_recording(path, duration, hz=100.0):
    """Positions along ``path`` (any number of samples, evenly timed) at tablet timestamps:
    about ``hz``, jittered, over ``duration`` seconds, with one repeated and one backward time."""
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.6, 1.4, int(duration * hz)) / hz)])
    t = t[t <= duration]
    u = np.linspace(0.0, duration, len(path))
    xy = np.column_stack([np.interp(t, u, path[:, 0]), np.interp(t, u, path[:, 1])])
    stamps = t.copy()
    stamps[len(t) // 3] = stamps[len(t) // 3 - 1]            # a repeated timestamp
    stamps[len(t) // 2] = stamps[len(t) // 2 - 1] - 0.004     # one that runs backwards
    return stamps, xy


def write_csv(file, t, xy):
    """A tablet's export: ``t`` in seconds, pixels to two decimals."""
    rows = "".join(f"{a:.4f},{x:.2f},{y:.2f}\n" for a, (x, y) in zip(t, xy))
    Path(file).write_text("t,x,y\n" + rows)


def load(file):
    """The stroke at RATE, printing what the loader cleaned."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        points = load_trajectory(file, rate=RATE)
    for w in caught:
        print(f"  note: {str(w.message).split(': ', 1)[1]}")
    return points


# The demonstration: the bundled spiral as a tablet would record it, drawn in 3 s.
spiral = load_demo("spiral") * PIXELS_PER_M * np.array([1.0, -1.0]) + 200.0   # pixels, y down
demo_t, demo_xy = pen_recording(spiral, duration=3.0)

# The redrawing: 1.25x slower, moved, turned, 1.3x bigger, with a smooth wobble of 1-2 px.
moved = Similarity(scale=1.3, angle=0.5, translation=np.array([60.0, -40.0]))
s = np.linspace(0.0, 1.0, len(spiral))
wobble = 1.5 * np.column_stack([np.sin(2 * np.pi * 3 * s + 1.0), np.sin(2 * np.pi * 2 * s)])
redrawing = moved.apply(spiral) + wobble
full_t, full_xy = pen_recording(redrawing, duration=3.75)
stop = full_t <= 0.4 * 3.75

with tempfile.TemporaryDirectory() as folder:
    write_csv(Path(folder) / "demo.csv", demo_t, demo_xy)
    write_csv(Path(folder) / "prompt.csv", full_t[stop], full_xy[stop])
    print(f"demonstration: {len(demo_t)} pen samples")
    demo = load(Path(folder) / "demo.csv")
    print(f"prompt: {stop.sum()} pen samples")
    prompt = load(Path(folder) / "prompt.csv")

model = GeoGP().fit(demo)
prediction = model.predict(prompt)
rest = redrawing[int(0.4 * len(redrawing)):]
error = shape_error(rest, prediction.positions)
print(f"{len(demo)} demo samples and {len(prompt)} prompt samples at {RATE} Hz; "
      f"{prediction.steps} predicted ({prediction.stop_reason}), shape error {100 * error:.2f} % of the rest")

# %%
# The demonstration, the redrawn prompt, its completion and the rest of the redrawing, on the
# tablet's axes (y down).
fig, ax = plt.subplots(figsize=(7, 5))
ax.plot(*demo.T, color="0.7", lw=1, label="demonstration (50 Hz)")
ax.plot(*rest.T, "k:", lw=1, label="rest of the redrawing")
ax.plot(*prompt.T, "k", lw=2, label="prompt: the redrawing's first 40 %")
ax.plot(*prediction.positions.T, "C0", label="completion")
ax.set_aspect("equal")
ax.invert_yaxis()
ax.set_xlabel("x (px)")
ax.set_ylabel("y (px, down)")
ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0))
fig.tight_layout()
plt.show()
