"""The rollout loop: one rendition's rollout, or several stepped together.

A skill of K renditions predicts a prompt's rest with one rollout per rendition
(:mod:`p2a.model.renditions`); each is a :class:`RolloutLane`, and :func:`roll_out` steps
every lane of a prediction in one loop. Each step has two parts:

- **The GP** — the window's distances to every training window, the kernel weights, the
  posterior mean, the nearest window and the guard's doubt: a dozen NumPy calls on arrays of
  a few hundred numbers, most of a step's cost. For lanes on the isotropic-RBF fast path of
  :class:`~p2a.gp.cached.CachedPredictor` (GeoGP's default kernel) it is one set of array
  operations over a leading lane axis for all of them (:class:`_BatchedMeans`): the lanes'
  training windows padded to the longest (a padded window is infinitely far, its weight
  exactly 0).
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
from p2a.gp.cached import CachedPredictor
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


def _batchable(lane: RolloutLane) -> bool:
    """Whether the lane's GP steps on the isotropic-RBF fast path (:class:`_BatchedMeans`)."""
    p = lane.model.gp.predictor
    return isinstance(p, CachedPredictor) and p._iso


def _padded(rows: list[np.ndarray], fill: float) -> np.ndarray:
    """Arrays of one shape but their first axis, stacked on a new first axis and padded with
    ``fill`` to the longest."""
    n = max(len(r) for r in rows)
    out = np.full((len(rows), n, *rows[0].shape[1:]), fill)
    for i, r in enumerate(rows):
        out[i, :len(r)] = r
    return out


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

    def variance(self, k: int, inputs: np.ndarray) -> np.ndarray:
        return self.stepper.variance(inputs)


class _BatchedMeans:
    """The GP answers of several isotropic-RBF lanes at once: their fast-path arrays stacked
    on a lane axis, one group per output (:class:`~p2a.gp.cached.CachedPredictor`'s tied
    group spread over the outputs, untied groups in output order)."""

    def __init__(self, lanes: list[RolloutLane], doubt: bool):
        preds = [lane.model.gp.predictor for lane in lanes]
        self.preds, self.doubt = preds, doubt
        m = preds[0].Y.shape[1]

        def per_output(p, a):   # a group's rows (G, ...) -> one row per output (m, ...)
            return np.repeat(a, m, axis=0) if p._order is None else a[np.argsort(p._order)]

        self.X = _padded([p.X for p in preds], 0.0)                                  # (L, N, D)
        self.X_sq = _padded([p._X_sq for p in preds], np.inf)                        # (L, N)
        self.half_inv_ls2 = np.stack([per_output(p, p._half_inv_ls2) for p in preds])  # (L, m, 1)
        weights = [p._w if p._order is None else per_output(p, p._w).T for p in preds]  # (N, m)
        self.weights = _padded(weights, 0.0).transpose(0, 2, 1)[..., None]          # (L, m, N, 1)
        self.share = np.stack([per_output(p, p._share) for p in preds])             # (L, m)
        self.lane_index = np.arange(len(preds))

    def __call__(self, windows: np.ndarray) -> list[tuple]:
        """``windows`` (L, D) -> each lane's (mean list, largest doubt or None, nearest)."""
        base = np.matmul(self.X, windows[:, :, None])[:, :, 0]                       # (L, N)
        base *= -2.0
        base += self.X_sq
        base += np.einsum("ld,ld->l", windows, windows)[:, None]
        nearest = base.argmin(axis=1)
        np.maximum(base, 0.0, out=base)
        e = np.exp(base[:, None, :] * self.half_inv_ls2)                             # (L, m, N)
        mean = np.matmul(e[:, :, None, :], self.weights)[:, :, 0, 0].tolist()        # (L, m)
        nearest = nearest.tolist()
        if not self.doubt:
            return list(zip(mean, [None] * len(mean), nearest))
        near = e[self.lane_index, :, nearest]                                        # (L, m)
        t = self.share * near
        t *= near
        return list(zip(mean, np.max(1.0 - t, axis=1).tolist(), nearest))

    def variance(self, k: int, inputs: np.ndarray) -> np.ndarray:
        return self.preds[k].variance(inputs)


class _Loop:
    """Every lane's rollout state; :meth:`run` steps them all."""

    def __init__(self, lanes: list[RolloutLane]):
        c = lanes[0].model.config
        self.lanes, self.w, self.layout = lanes, c.window, lanes[0].model.layout
        doubt = c.extrapolation_guard is not None     # the guard reads the GP's doubt
        batched = [i for i, lane in enumerate(lanes) if _batchable(lane)] if len(lanes) > 1 else []
        if len(batched) < 2:
            batched = []
        self.groups = [(batched, _BatchedMeans([lanes[i] for i in batched], doubt))] if batched else []
        self.groups += [([i], _LaneMeans(lane, doubt)) for i, lane in enumerate(lanes) if i not in batched]
        steppers = {members[0]: means.stepper for members, means in self.groups if len(members) == 1}
        self.steps = [self._feature_step(lane, steppers.get(i, lane.model.gp.predictor))
                      for i, lane in enumerate(lanes)]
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
            group = next((members, means) for members, means in self.groups if i in members)
            stds = np.sqrt(group[1].variance(group[0].index(i), inputs[:h])) * gp.y_scale
        else:
            stds = np.empty((0, self.layout.n_xi))
        pos_var = position_variance(stds, xi[:h, 0], self.decoders[i].scale)
        return out[:h].copy(), stds, pos_var, reason
