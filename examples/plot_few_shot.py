"""
Few-shot: a skill from three renditions
=======================================

One demonstration cannot say how drawings of a skill vary; three can. ``GeoGP().fit`` takes
a list of renditions (any lengths, placements, scales and rotations), predicts with each,
weights the predictions by how well each rendition explains the prompt, and draws its tube
from a calibration fitted for that many renditions. ``learn`` adds one more later.

The renditions here are three of LASA's seven demonstrations of the ``Sshape`` pattern; the
prompt is a sixth, moved and turned. On this prompt the two errors are alike; what the
renditions change is the tube, which now knows how drawings of the skill vary.
"""

import matplotlib.pyplot as plt

from p2a import GeoGP, Similarity
from p2a.datasets.lasa import load_shape
from p2a.metrics import shape_error

demos = load_shape("Sshape")                     # 7 repetitions of the pattern, (200, 2) each
truth = Similarity(scale=1.3, angle=0.8).apply(demos[5])
cut = int(0.4 * len(truth))

one = GeoGP().fit(demos[0]).predict(truth[:cut])
three = GeoGP().fit(demos[:3]).predict(truth[:cut])
for label, prediction in (("1 rendition", one), ("3 renditions", three)):
    print(f"{label:>13}: shape error {100 * shape_error(truth[cut:], prediction.positions):.2f} %, "
          f"95 % tube {1000 * prediction.tube(0.95).mean():.1f} mm on average")

# %%
# Both predictions with their tubes.
fig, axes = plt.subplots(1, 2, figsize=(9, 4.5), sharex=True, sharey=True)
for ax, (label, prediction) in zip(axes, (("1 rendition", one), ("3 renditions", three))):
    ax.plot(*truth.T, "k:", label="truth")
    ax.plot(*truth[:cut].T, "k", lw=2, label="prompt")
    ax.plot(*prediction.positions.T, "C0", label="GeoGP")
    for p, r in zip(prediction.positions[::6], prediction.tube(0.95)[::6]):
        ax.add_patch(plt.Circle(p, r, color="C0", alpha=0.08, lw=0))
    ax.set_aspect("equal")
    ax.set_title(label)
axes[0].legend(fontsize=8)
plt.show()
