"""
A word with repeated letters
============================

A compound demonstration passes through similar-looking places more than once (the two
``s`` pairs of *mississippi*): the continuation must carry on from the right one. The prompt
is the first 60 % of the word, moved and scaled; GeoGP writes the rest.
"""

import matplotlib.pyplot as plt
import numpy as np

from p2a import GeoGP, Similarity
from p2a.datasets.compound_corpus import get_compound
from p2a.metrics import shape_error

demo = get_compound("word_mississippi_oblique").points
truth = Similarity(scale=1.4, angle=-0.2, translation=np.array([0.0, 0.05])).apply(demo)
cut = int(0.6 * len(truth))
prediction = GeoGP().fit(demo).predict(truth[:cut])
print(f"{len(demo)} samples; shape error {100 * shape_error(truth[cut:], prediction.positions):.3f} %")

# %%
fig, ax = plt.subplots(figsize=(9, 3))
ax.plot(*truth[:cut].T, "k", lw=1.5, label="prompt")
ax.plot(*prediction.positions.T, "C0", lw=1.5, label="GeoGP")
ax.set_aspect("equal")
ax.legend(fontsize=8, loc="upper right")
plt.show()
