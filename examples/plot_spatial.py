"""
A 3-D skill
===========

The same code serves ``(T, 3)`` skills: the prediction turns, scales and moves with the
prompt for any rotation of space. The demonstration is a trefoil knot from the 3-D corpus.
"""

import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.transform import Rotation

from p2a import GeoGP, Similarity
from p2a.datasets.space_corpus import get_space_shape
from p2a.metrics import shape_error

demo = get_space_shape("trefoil_knot").points
turn = Rotation.from_euler("xyz", [0.6, -0.4, 1.1]).as_matrix()
truth = Similarity(scale=0.8, rotation=turn, translation=np.array([0.1, 0.0, 0.2])).apply(demo)
cut = int(0.5 * len(truth))
prediction = GeoGP().fit(demo).predict(truth[:cut])
print(f"shape error {100 * shape_error(truth[cut:], prediction.positions):.3f} % of the rest")

# %%
ax = plt.figure(figsize=(5, 5)).add_subplot(projection="3d")
ax.plot(*truth[:cut].T, "k", lw=2, label="prompt")
ax.plot(*truth[cut:].T, "k:", label="truth")
ax.plot(*prediction.positions.T, "C0", label="GeoGP")
ax.legend(fontsize=8)
plt.show()
