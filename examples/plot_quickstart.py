"""
Complete a moved, turned and scaled prompt
==========================================

Fit GeoGP on one bundled demonstration, draw the first 40 % of it again moved, turned by
0.6 rad and scaled by 1.5, and let GeoGP predict the rest.

The 95 % tube depends on what the prompt is expected to be. The ``default`` calibration is
fitted on other repetitions of the same pattern (LASA's seven demonstrations of each shape):
a new drawing departs from the demonstration by centimetres, and the tube says so even when
this prompt happens to be an exact copy. ``default_repeat`` is fitted on repeats of the
demonstration itself, as a teleoperator redrawing the shown skill makes: its tube is a
fraction of a millimetre.
"""

import matplotlib.pyplot as plt
import numpy as np

from p2a import GeoGP, Similarity
from p2a.datasets.demos import load_demo

demo = load_demo("s")                                   # (T, 2) metres, 20 Hz
moved = Similarity(scale=1.5, angle=0.6, translation=np.array([0.05, -0.02]))
truth = moved.apply(demo)
cut = int(0.4 * len(demo))

predictions = {}
for calibration in ("default", "default_repeat"):
    predictions[calibration] = GeoGP(calibration=calibration).fit(demo).predict(truth[:cut])
    tube = predictions[calibration].tube(0.95)
    print(f"{calibration:>15}: {predictions[calibration].steps} samples predicted, "
          f"95 % tube half-width {tube.mean() * 1000:.1f} mm on average")

n = min(predictions["default"].steps, len(truth) - cut)
gap = np.linalg.norm(predictions["default"].positions[:n] - truth[cut:cut + n], axis=1)
print(f"mean distance to the truth: {gap.mean() * 1000:.2f} mm")

# %%
# The prediction, the truth and each tube (the 95 % half-width around every fifth sample).
fig, axes = plt.subplots(1, 2, figsize=(9, 4.5), sharex=True, sharey=True)
for ax, (calibration, prediction) in zip(axes, predictions.items()):
    ax.plot(*demo.T, color="0.7", label="demonstration")
    ax.plot(*truth[:cut].T, "k", lw=2, label="prompt")
    ax.plot(*truth[cut:].T, "k:", label="truth")
    ax.plot(*prediction.positions.T, "C0", label="GeoGP")
    for p, r in zip(prediction.positions[::5], prediction.tube(0.95)[::5]):
        ax.add_patch(plt.Circle(p, r, color="C0", alpha=0.08, lw=0))
    ax.set_aspect("equal")
    ax.set_title(f"calibration={calibration!r}")
axes[0].legend(loc="lower left", fontsize=8)
plt.show()
