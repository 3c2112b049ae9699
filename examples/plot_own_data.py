"""
Your own data: units and sample rate do not matter
==================================================

A trajectory is a ``(T, 2)`` or ``(T, 3)`` array in any unit. Here one drawing is saved as a
CSV in millimetres, read back, resampled from uneven pen timestamps to a fixed period with
:func:`~p2a.datasets.demos.resample`, and completed; the same drawing in metres, at another
rate, gives the same relative error.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from p2a import GeoGP
from p2a.datasets.demos import load_demo, load_trajectory, resample, save_trajectory
from p2a.metrics import shape_error

demo_m = load_demo("spiral")                              # metres, 20 Hz
with tempfile.TemporaryDirectory() as folder:
    path = Path(folder) / "spiral_mm.csv"
    save_trajectory(path, demo_m * 1000.0)                 # header t,x,y
    demo_mm = load_trajectory(path)

rng = np.random.default_rng(0)
times = np.cumsum(rng.uniform(0.03, 0.07, len(demo_mm)))  # about 20 Hz, unevenly, seconds
demo_mm_fast = resample(demo_mm, times, dt=0.02)           # 50 Hz, not 20 Hz

for label, demo in (("metres, 20 Hz", demo_m), ("millimetres, 50 Hz", demo_mm_fast)):
    cut = int(0.5 * len(demo))
    prediction = GeoGP().fit(demo).predict(demo[:cut])
    error = shape_error(demo[cut:], prediction.positions)
    print(f"{label:>20}: {len(demo)} samples, shape error {100 * error:.3f} % of the rest")

# %%
# The resampled millimetre drawing and its completion.
cut = int(0.5 * len(demo_mm_fast))
prediction = GeoGP().fit(demo_mm_fast).predict(demo_mm_fast[:cut])
fig, ax = plt.subplots(figsize=(4.5, 4.5))
ax.plot(*demo_mm_fast[:cut].T, "k", lw=2, label="prompt (mm)")
ax.plot(*prediction.positions.T, "C0", label="completion")
ax.set_aspect("equal")
ax.legend(fontsize=8)
plt.show()
