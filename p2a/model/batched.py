"""The rollout loop: one rendition's rollout, or several stepped together.

A skill of K renditions predicts a prompt's rest with one rollout per rendition
(:mod:`p2a.model.renditions`); each is a :class:`RolloutLane`, and :func:`roll_out` steps
every lane of a prediction in one loop. Each step has two parts:

- **The GP** — the window's distances to every training window, the kernel weights, the
  posterior mean, the nearest window and the guard's doubt: a dozen NumPy calls on arrays of
  a few hundred numbers, most of a step's cost. For lanes on the isotropic-RBF fast path of
  :class:`~p2a.gp.cached.CachedPredictor` (GeoGP's default kernel) it is one set of array
  operations over a leading lane axis for all of them
  (:class:`~p2a.gp.cached.StackedPredictors`).
- **The rest** — the feature update, the renormalisation, the replay guard, the decoding and
  the stopping rule — is a few dozen operations on 3 or 4 numbers per lane, done in Python
  floats lane by lane (:meth:`FeatureStep.advance <p2a.model.rollout.FeatureStep.advance>`,
  :class:`~p2a.model.rollout.EndTest`): as NumPy array operations over the lanes each would
  cost about what it costs for one lane in floats (a call's overhead, ~1 µs, against ~0.1 µs
  for a float operation), so batching it would save nothing at a few lanes.

Lanes end on their own (their stopping rule, their cap): an ended lane is frozen and no longer
recorded (the done mask), and the loop ends when every lane has. The variances are computed
once per lane after the loop (one triangular solve against its own Cholesky factor).

Not batched: a lane alone (one rendition: its own GP call, so a one-rendition prediction is
bit for bit the plain one-step-at-a-time rollout, ``tests/model/test_batched.py``), and lanes
of local experts (long demonstrations), ARD, Matérn or kernel-module GPs, which step the same
loop with their own GP call each. Batched lanes differ from their own rollouts by rounding only (a batched
matrix product sums in another order): at most 1.1e-11 of the skill's size over 184
predictions of bundled demos, LASA shapes of three renditions and Omniglot characters of
three drawers (``tests/model/test_batched.py`` checks 1e-9).

>>> from p2a import GeoGP
>>> from p2a.datasets.demos import load_demo
>>> from p2a.geometry import Similarity
>>> s = load_demo("s")
>>> model = GeoGP().fit([s, 1.3 * s[::2], s[4:]])
>>> lanes = [RolloutLane(m, m.frame.encode(m.demo[:40]), Similarity(), 30) for m in [model] + model.others]
>>> [(len(positions), reason) for positions, stds, pos_var, reason in roll_out(lanes)]
[(30, 'max_steps'), (30, 'max_steps'), (30, 'max_steps')]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from p2a.geometry.similarity import Similarity
from p2a.gp.cached import StackedPredictors
from p2a.model.rollout import EndTest, FeatureStep, PositionDecoder, ReplayGuard, position_variance

__all__ = ["RolloutLane", "roll_out"]


@dataclass
class RolloutLane:
    """One rollout to run: a one-rendition GeoGP ``model`` rolled forward from the features
    ``hist`` (k ≥ w, 1 + d) in its demo frame, mapped into the prompt's frame by ``T``, for at
    most ``steps`` samples. ``stop``: the stopping rule is on; ``guarded``: the rollout has no
    caller's cap (the rule may then recover a passed end point or end with the demo's phase);
    ``phase``: the training window the alignment matched the prompt's end to (local experts
    start there); ``armed``: the end test is armed from the start (else by the history's path)."""

    model: object
    hist: np.ndarray
    T: Similarity
    steps: int
    stop: bool = True
    guarded: bool = False
    phase: int | None = None
    armed: bool = False


def roll_out(lanes: list[RolloutLane]) -> list[tuple]:
    """Each lane's rollout ``(positions (h, d), stds (h, 1 + d), pos_var (h,), reason)``, in
    the lanes' order, all stepped in one loop (see the module). The lanes share one window,
    feature kind and guard (a skill's renditions do); ``ValueError`` otherwise."""
    lanes = list(lanes)
    if not lanes:
        return []
    c0 = lanes[0].model.config
    for k, lane in enumerate(lanes[1:], start=2):
        c = lane.model.config
        if (c.window, c.features, c.extrapolation_guard) != (c0.window, c0.features, c0.extrapolation_guard):
            raise ValueError(f"lane {k} steps another window, feature kind or guard than lane 1: "
                             "only lanes of one model configuration roll out together")
    return _Loop(lanes).run()


class _LaneMeans:
    """One lane's GP answer for its window, by its own stepper: ``[(mean list, doubt or
    None, nearest)]``."""

    def __init__(self, lane: RolloutLane, doubt: bool):
        self.stepper, self.doubt = lane.model.gp.predictor.stepper(lane.phase), doubt

    def __call__(self, windows: np.ndarray) -> list[tuple]:
        if not self.doubt:
            mean, nearest = self.stepper.mean_one_nearest(windows[0])
            return [(mean.tolist(), None, nearest)]
        mean, doubt, nearest = self.stepper.mean_doubt_nearest(windows[0])
        return [(mean.tolist(), float(doubt.max()), nearest)]


class _BatchedMeans:
    """The GP answers of several isotropic-RBF lanes at once
    (:class:`~p2a.gp.cached.StackedPredictors`), as :class:`_LaneMeans` gives them."""

    def __init__(self, lanes: list[RolloutLane], doubt: bool):
        self.stacked, self.doubt = StackedPredictors([lane.model.gp.predictor for lane in lanes]), doubt

    def __call__(self, windows: np.ndarray) -> list[tuple]:
        """``windows`` (L, D) -> each lane's (mean list, largest doubt or None, nearest)."""
        mean, doubt, nearest = self.stacked.mean_doubt_nearest(windows, self.doubt)
        doubt = [None] * len(mean) if doubt is None else doubt.tolist()
        return list(zip(mean.tolist(), doubt, nearest.tolist()))


class _Loop:
    """Every lane's rollout state; :meth:`run` steps them all."""

    def __init__(self, lanes: list[RolloutLane]):
        c = lanes[0].model.config
        self.lanes, self.w, self.layout = lanes, c.window, lanes[0].model.layout
        doubt = c.extrapolation_guard is not None     # the guard reads the GP's doubt
        batched = [i for i, lane in enumerate(lanes)
                   if StackedPredictors.stackable(lane.model.gp.predictor)] if len(lanes) > 1 else []
        if len(batched) < 2:
            batched = []
        self.groups = [(batched, _BatchedMeans([lanes[i] for i in batched], doubt))] if batched else []
        self.groups += [([i], _LaneMeans(lane, doubt)) for i, lane in enumerate(lanes) if i not in batched]
        # each lane's rollout view of its GP: its own stepper, or (batched) the predictor itself
        own = {members[0]: means.stepper for members, means in self.groups if len(members) == 1}
        self.steppers = [own.get(i, lane.model.gp.predictor) for i, lane in enumerate(lanes)]
        self.steps = [self._feature_step(lane, st) for lane, st in zip(lanes, self.steppers)]
        self.decoders = [PositionDecoder(lane.model.frame, lane.T) for lane in lanes]
        self.ends = [lane.T.apply(lane.model.demo[-1]) for lane in lanes]
        self.tests = [self._end_test(lane, d) for lane, d in zip(lanes, self.decoders)]

    @staticmethod
    def _feature_step(lane: RolloutLane, stepper) -> FeatureStep:
        """The lane's feature step over its GP's rollout view ``stepper``."""
        m, c = lane.model, lane.model.config
        guard = None if c.extrapolation_guard is None else ReplayGuard(
            m.frame, m.demo, c.window, **c.extrapolation_guard)
        return FeatureStep(stepper, m.layout, m.gp.y_scale, m.gp.y_mean, c.renormalise, guard)

    @staticmethod
    def _end_test(lane: RolloutLane, decoder: PositionDecoder) -> EndTest:
        """The lane's stopping rule (``EndTest``): δ_d and δ_σ for its similarity, armed where
        the history has been more than 2 δ_d from the end point (or by ``lane.armed``)."""
        m, c, w = lane.model, lane.model.config, lane.model.config.window
        end = lane.T.apply(m.demo[-1])
        delta_d, delta_sigma = m._thresholds(lane.T)
        far = bool(np.any(np.linalg.norm(decoder.many(lane.hist) - end, axis=1) > 2 * delta_d))
        on = lane.guarded and lane.stop
        return EndTest(delta_d, delta_sigma, armed=lane.armed or far, phase_at=m.end_phase, window=w,
                       at_closest=c.stop_at_closest, enabled=lane.stop,
                       recover=c.stop_recover if on else None,
                       last_window=len(m.demo) - w - 1 if on and c.stop_phase_end else None)

    def run(self) -> list[tuple]:
        """Step every lane until each has stopped or reached its cap; the lanes' rollouts."""
        L, w, layout = len(self.lanes), self.w, self.layout
        cap = [max(int(lane.steps), 0) for lane in self.lanes]
        H = max(cap)
        zeta = np.zeros((L, w + H, layout.n_zeta))     # each lane's last w history rows, then its steps
        for i, lane in enumerate(self.lanes):
            zeta[i, :w] = layout.zeta(lane.hist)[-w:]
        inputs = np.empty((L, H, layout.inputs(w)))
        xi, out = np.empty((L, H, layout.n_xi)), np.empty((L, H, layout.dim))
        prev = np.stack([lane.hist[-1] for lane in self.lanes])
        floats = prev.tolist()                       # each lane's last feature, as floats
        ends = [e.tolist() for e in self.ends]
        positions = [[0.0] * layout.dim for _ in range(L)]
        length, reasons = list(cap), ["max_steps"] * L
        active = [i for i in range(L) if cap[i] > 0]
        delta_sigma = [t.delta_sigma for t in self.tests]
        for h in range(H):
            if not active:
                break
            inputs[:, h] = zeta[:, h:h + w].reshape(L, -1)
            answers = self._answers(inputs[:, h], active)
            for i in list(active):
                floats[i], index = self.steps[i].advance(floats[i], *answers[i])
                positions[i] = p = self.decoders[i].one_floats(floats[i])
                # E_σ = ‖σ_latent² + σn²‖ ≥ ‖σn‖ = δ_σ for every sample (the latent variance is
                # ≥ 0), so the σ part of the rule never binds (δ_σ is passed as E_σ, its lower
                # bound, so no rounding can make it bind) and the variances can wait.
                verdict = self.tests[i].step(math.dist(p, ends[i]), delta_sigma[i], index)
                if verdict != EndTest.GO or h + 1 == cap[i]:
                    length[i] = h + (verdict != EndTest.STOP_BEFORE)
                    reasons[i] = "max_steps" if verdict == EndTest.GO else "converged"
                    active.remove(i)
            nxt = np.array(floats)                   # an ended lane keeps its last feature
            zeta[:, w + h, :layout.n_xi] = nxt
            if layout.n_zeta > layout.n_xi:
                np.subtract(nxt, prev, out=zeta[:, w + h, layout.n_xi:])
            prev = xi[:, h] = nxt
            out[:, h] = positions
        return [self._result(i, length[i], reasons[i], inputs[i], xi[i], out[i]) for i in range(L)]

    def _answers(self, windows: np.ndarray, active: list[int]) -> dict:
        """The GP's answer for each active lane's window, by group (an ended lane's window is
        still in its group's batch: frozen, its answer unread)."""
        answers = {}
        for members, means in self.groups:
            if len(members) == 1 and members[0] not in active:
                continue
            batch = windows[members] if len(members) > 1 else windows[members[0]][None]
            answers.update(zip(members, means(batch)))
        return answers

    def _result(self, i: int, h: int, reason: str, inputs, xi, out) -> tuple:
        """Lane ``i``'s rollout of ``h`` samples, after its stopping rule's recovery."""
        test = self.tests[i]
        if reason == "max_steps" and test.recovered is not None:
            h, reason = test.recovered + 1, "converged"
        elif reason == "max_steps" and test.phase_ended is not None:
            h, reason = test.phase_ended + 1, "phase_end"
        gp = self.lanes[i].model.gp
        if h:
            stds = np.sqrt(self.steppers[i].variance(inputs[:h])) * gp.y_scale
        else:
            stds = np.empty((0, self.layout.n_xi))
        pos_var = position_variance(stds, xi[:h, 0], self.decoders[i].scale)
        return out[:h].copy(), stds, pos_var, reason
