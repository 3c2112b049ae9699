"""
Recognise a skill and complete it
=================================

A :class:`~p2a.skills.library.SkillLibrary` holds one GeoGP per skill. Given a prompt it
aligns it with every skill, turns the alignment scores into probabilities, and completes the
prompt with the most probable skill, or says the prompt is ambiguous.
"""

import matplotlib.pyplot as plt
import numpy as np

from p2a import Similarity, SkillLibrary
from p2a.datasets.demos import demo_names, load_demo

library = SkillLibrary()
for name in demo_names():
    library.add(name, load_demo(name))

truth = Similarity(scale=0.7, angle=-1.2, translation=np.array([0.1, 0.0])).apply(load_demo("heart"))
prompt = truth[: int(0.45 * len(truth))]
found = library.classify(prompt)
print(f"recognised {found.skill!r}, ambiguous: {found.ambiguous}")
skill, prediction = library.complete(prompt)

# %%
# The probabilities and the completion.
fig, (left, right) = plt.subplots(1, 2, figsize=(9, 4))
names = list(found.probabilities)
left.barh(names, [found.probabilities[n] for n in names], color="C0")
left.set_xlabel("probability")
left.set_xlim(0, 1)
right.plot(*truth.T, "k:", label="truth")
right.plot(*prompt.T, "k", lw=2, label="prompt")
right.plot(*prediction.positions.T, "C0", label=f"completed as {skill!r}")
right.set_aspect("equal")
right.legend(fontsize=8)
fig.tight_layout()
plt.show()
