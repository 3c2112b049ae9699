"""The GeoGP rollout in parts: the step, the decoding, the variance and the stopping rule.

:class:`FeatureStep` turns one window of ζ into the next feature ξ̃ (the GP's mean increment,
then back onto the sphere; :class:`ReplayGuard` hands it to the demo's own step where the GP
extrapolates); :class:`PositionDecoder` maps a feature to a position in the
prompt's frame; :func:`position_variance` linearises the decoding to give each predicted
sample's positional variance; :class:`EndTest` is the stopping rule, and
:func:`approach_end` lands a stopped prediction on the end point. ``GeoGP._rollout`` only
strings them together. All of them work for d = 2 and d = 3 (:class:`FeatureLayout`).
"""

from __future__ import annotations

import math

import numpy as np

# imported with the module, not at the first noisy prompt: the first import takes ~0.5 s,
# which a takeover would otherwise pay in its latency
from scipy.signal import savgol_filter

from p2a.geometry.paths import arc_length
from p2a.geometry.similarity import Similarity
from p2a.model.features import FeatureFrame, FeatureLayout, renormalised_floats


class FeatureStep:
    """One rollout step: a window (w · n_zeta,) -> the next ξ̃ (n_xi,) and the index of the
    training window nearest it.

    ``stepper`` is the GP's rollout view (``mean_one_nearest(x) -> (mean, nearest)``, the
    mean in the GP's standardised units); ``y_scale``, ``y_mean`` (n_xi,) undo the
    standardisation. With ``renormalise`` the new direction is put back on the sphere. With a
    ``guard`` (:class:`ReplayGuard`; the stepper then answers ``mean_doubt_nearest(x) ->
    (mean, doubt, nearest)``) the step blends into the demo's own where the GP doubts, and
    the index returned is the guard's phase.

    >>> class Zero:
    ...     def mean_one_nearest(self, x): return np.zeros(3), 0
    >>> step = FeatureStep(Zero(), FeatureLayout(2), np.ones(3), np.array([0.1, 0.0, 0.0]), True)
    >>> step(np.zeros(30), np.array([0.5, 1.0, 0.5]))
    (array([0.6, 1. , 0.5]), 0)
    """

    def __init__(self, stepper, layout: FeatureLayout, y_scale, y_mean, renormalise: bool,
                 guard: ReplayGuard | None = None):
        self.renormalise = renormalise
        # the step's arithmetic on its 1 + d numbers runs on Python floats, in NumPy's order
        # of operations (so with its results); NumPy's cost per call dominated it. The
        # standardisation's scale and offset are kept as floats only
        self._scale = np.broadcast_to(y_scale, layout.n_xi).tolist()
        self._offset = np.broadcast_to(y_mean, layout.n_xi).tolist()
        self.guard = guard
        self.mean_one = stepper.mean_one_nearest
        if guard is not None:
            self.mean_doubt = stepper.mean_doubt_nearest

    def __call__(self, window: np.ndarray, prev: np.ndarray) -> tuple[np.ndarray, int]:
        if self.guard is None:
            mean, nearest = self.mean_one(window)
            nxt, index = self.advance(prev.tolist(), mean.tolist(), None, nearest)
        else:
            mean, doubt, nearest = self.mean_doubt(window)
            nxt, index = self.advance(prev.tolist(), mean.tolist(), float(doubt.max()), nearest)
        return np.array(nxt), index

    def advance(self, before: list, mean: list, doubt: float | None, nearest: int) -> tuple[list, int]:
        """The step from the GP's answer for the window: the previous ξ̃ ``before`` and the
        standardised ``mean`` (n_xi floats each), the largest ``doubt`` over the outputs
        (None without a guard) and the nearest training window -> the next ξ̃ (n_xi floats)
        and the index (:meth:`__call__` after the GP; the rollout loop asks the GP for every
        rendition's window at once, :mod:`p2a.model.batched`)."""
        nxt = [p + m * s + o for p, m, s, o in zip(before, mean, self._scale, self._offset)]
        if self.renormalise:
            nxt = renormalised_floats(nxt)
        if self.guard is None:
            return nxt, nearest
        blended, phase = self.guard(before, nxt, doubt, nearest)
        if self.renormalise and blended is not nxt:
            blended = renormalised_floats(blended)
        return blended, phase


class ReplayGuard:
    """Where the GP extrapolates, its step is handed over to the demonstration's own step.

    Far from every training window the GP's mean falls back to its prior (the mean
    increment), and a rollout that has left the demo's windows — a prompt from another demonstration
    meeting a cusp or a sharp corner slightly off the demo's path — drifts away and runs to
    the step guard. The GP says when: its *doubt* δ, the latent variance as a fraction of the
    prior variance given the nearest training window (an upper bound on the full GP's, at no
    extra cost per step; largest over the outputs; :meth:`p2a.gp.cached.CachedPredictor.mean_doubt_nearest`).
    With weight a = (δ − δ₀) / (``full_at`` − δ₀), clipped to [0, 1], δ₀ = ``ignore_below``,
    the next feature is (1 − a) ξ̃_GP + a ξ̃_replay, where ξ̃_replay is the previous sample
    moved by the demo's step at the rollout's phase (in the demo frame; ``frame`` encodes
    and decodes). The phase is the nearest training window while δ < ``track_below``, and
    advances one window per step after that, so the replay goes on through the
    demonstration instead of repeating one step. On the demo's own windows δ < δ₀ and the
    step is the GP's alone.

    ``demo`` (T, d) in the frame's coordinates; ``window`` w: training window i ends at demo
    sample i + w − 1, so its next step is demo[i + w] − demo[i + w − 1].

    >>> from p2a.geometry import rotation
    >>> demo = np.c_[np.linspace(0.0, 1.0, 12), np.zeros(12)]
    >>> frame = FeatureFrame(demo[0], rotation(0.0), 1.0)
    >>> guard = ReplayGuard(frame, demo, window=2, full_at=0.1, track_below=0.05, ignore_below=0.01)
    >>> nxt, phase = guard(frame.encode(demo[3:4])[0], np.array([9.0, 9.0, 9.0]), 1.0, 2)
    >>> np.allclose(frame.decode(np.array([nxt])), demo[4]), phase     # all doubt: the demo's step
    (True, 2)
    """

    def __init__(self, frame: FeatureFrame, demo: np.ndarray, window: int, full_at: float,
                 track_below: float, ignore_below: float):
        if not 0.0 <= ignore_below < full_at:
            raise ValueError(f"ignore_below ({ignore_below!r}) must be >= 0 and below "
                             f"full_at ({full_at!r})")
        self.frame, self.window = frame, window
        self.steps = np.diff(np.asarray(demo, dtype=float), axis=0) @ frame.axes  # frame axes
        self._step_lists = self.steps.tolist()   # one row a step, as Python floats
        self.full_at, self.track_below, self.ignore_below = full_at, track_below, ignore_below
        self.phase: int | None = None

    def __call__(self, prev, gp_next, doubt: float, nearest: int) -> tuple[list[float], int]:
        """The next feature (n_xi floats) from the previous one and the GP's proposal (each
        n_xi floats: a list or an array), its doubt and its nearest training window; and the
        rollout's phase (a training window index). ``gp_next`` itself comes back where the
        GP is trusted."""
        if self.phase is None or doubt < self.track_below:
            self.phase = nearest
        else:
            self.phase = min(self.phase + 1, len(self.steps) - self.window)
        a = min((doubt - self.ignore_below) / (self.full_at - self.ignore_below), 1.0)
        if a <= 0.0:
            return gp_next, self.phase
        return ([(1.0 - a) * g + a * r for g, r in zip(gp_next, self._replayed(prev))],
                self.phase)

    def _replayed(self, prev) -> list[float]:
        """``prev`` moved by the demo's step at the phase: FeatureFrame.encode(decode(prev) +
        step) for one sample, in the frame's axes (a few scalar operations)."""
        r_max = self.frame.r_max
        r0, *v = (float(x) for x in prev)
        u = [2.0 * a - 1.0 for a in v]
        k = r0 * r_max / (math.hypot(*u) or 1.0)
        q = [k * a + b for a, b in zip(u, self._step_lists[self.phase + self.window - 1])]
        r = math.hypot(*q)
        if r > 0:
            return [r / r_max, *[(a / r + 1.0) / 2.0 for a in q]]
        return [0.0, *v]   # at the origin: keep the direction


class PositionDecoder:
    """Features ξ̃ in the demo frame -> positions in the prompt's frame: ``T ∘ frame.decode``,
    with the similarity folded into one (d, d) matrix so a step is a few scalar operations.

    >>> from p2a.geometry import rotation
    >>> dec = PositionDecoder(FeatureFrame(np.zeros(2), rotation(0.0), 2.0), Similarity(3.0, 0.0, [1.0, 0.0]))
    >>> dec.one(np.array([0.5, 0.5, 1.0]))      # r̄ = 1 along +y, scaled by 3, moved by (1, 0)
    array([1., 3.])
    """

    def __init__(self, frame: FeatureFrame, T: Similarity):
        self.origin = T.apply(frame.origin)
        self._origin = self.origin.tolist()
        self.matrix = (T.scale * frame.r_max) * (T.rotation @ frame.axes)
        self.scale = T.scale * frame.r_max      # prompt units per unit of r̃

    def one(self, xi: np.ndarray) -> np.ndarray:
        """One ξ̃ (1 + d,) -> one position (d,)."""
        return np.array(self.one_floats(xi.tolist()))

    def one_floats(self, xi: list) -> list:
        """:meth:`one` on 1 + d floats -> d floats (the rollout loop's)."""
        r, *v = xi
        u = [2.0 * a - 1.0 for a in v]
        k = r / (math.hypot(*u) or 1.0)
        # the product stays NumPy's (its rounding differs from the plain sums); the rest is
        # elementwise, where floats give NumPy's results at a fraction of its cost per call
        return [o + k * m for o, m in zip(self._origin, (self.matrix @ u).tolist())]

    def many(self, xi: np.ndarray) -> np.ndarray:
        """ξ̃ (T, 1 + d) -> positions (T, d)."""
        u = 2 * xi[:, 1:] - 1
        norm = np.hypot.reduce(u, axis=1)
        return self.origin + ((xi[:, 0] / np.where(norm > 0, norm, 1.0))[:, None] * u) @ self.matrix.T


def position_variance(feature_std: np.ndarray, radii: np.ndarray, scale: float) -> np.ndarray:
    """Each predicted sample's positional variance (h,) in prompt units, from the features'
    predictive std (h, 1 + d) and radii r̃ (h,), linearising p = r̄ u: σ_r² along the radius
    plus r̃² times the direction's variance across it. The direction u = 2ξ̃ − 1 has variance
    4σ² per component, of which the tangent plane keeps (d − 1)/d, so the factor is
    4 (d − 1)/d (2 in the plane). ``scale``: prompt units per unit of r̃.

    >>> float(position_variance(np.array([[0.1, 0.0, 0.0]]), np.array([1.0]), 2.0)[0])
    0.04000000000000001
    """
    d = feature_std.shape[1] - 1
    tangent = 4.0 * (d - 1) / d * np.sum(feature_std[:, 1:] ** 2, axis=1)
    return scale ** 2 * (feature_std[:, 0] ** 2 + radii ** 2 * tangent)


class EndTest:
    """The stopping rule, one :meth:`step` per predicted sample (docs/method.md, *Stopping rule*).

    Stop once E_σ ≥ δ_σ and E_d ≤ δ_d, where E_d is the distance to the demo's end point
    mapped into the prompt frame, but only when the test is *armed* — the path has been more
    than 2 δ_d from the end point, so closed shapes that start at their end are not stopped
    at once — and *in phase*: the rollout's nearest training window is ``phase_at`` samples
    through the demo (None: always), so a path passing near its end point early goes on.
    With ``at_closest`` the rollout goes on inside the δ_d ball while it still approaches the
    end point and stops at the closest approach. ``enabled=False`` never stops. With
    ``recover`` (a factor ≥ 1; 0 or None: off) the test also remembers the closest approach, armed and in
    phase, within ``recover`` × δ_d: :attr:`recovered` is its sample index (None: there was
    none), for a rollout that passed its end point just outside δ_d and ran on. With
    ``last_window`` (the index of the demonstration's last training window) it also
    remembers :attr:`phase_ended`, the first sample whose nearest training window is that one
    (armed): where the rollout's own phase says the demonstration has ended.

    >>> t = EndTest(1.0, 0.0, armed=True, phase_at=None, window=2, at_closest=True)
    >>> [t.step(d, 1.0, 0) for d in (3.0, 0.8, 0.5, 0.6)]
    [0, 0, 0, -1]
    """

    GO, STOP, STOP_BEFORE = 0, 1, -1   # go on; stop after this sample; stop before it

    def __init__(self, delta_d: float, delta_sigma: float, *, armed: bool, phase_at,
                 window: int, at_closest: bool, enabled: bool = True, recover: float | None = None,
                 last_window: int | None = None):
        self.delta_d, self.delta_sigma = delta_d, delta_sigma
        self.armed, self.phase_at, self.window = armed, phase_at, window
        self.in_phase = phase_at is None
        self.at_closest, self.enabled = at_closest, enabled
        self.best = math.inf
        self.recover_d = recover * delta_d if recover else -math.inf   # -inf: never
        self.recovered: int | None = None
        self.last_window = last_window
        self.phase_ended: int | None = None
        self._steps = 0

    def step(self, e_d: float, e_sigma: float, nearest: int) -> int:
        """The verdict for a sample at distance ``e_d`` from the end, with predictive std
        norm ``e_sigma``, whose window's nearest training window is ``nearest``."""
        self.in_phase = self.in_phase or nearest + self.window >= self.phase_at
        self.armed = self.armed or e_d > 2 * self.delta_d
        if self.armed and self.in_phase and e_d <= self.recover_d:
            self.recover_d, self.recovered = e_d, self._steps
        if (self.phase_ended is None and self.last_window is not None and self.armed
                and nearest >= self.last_window):
            self.phase_ended = self._steps
        self._steps += 1
        if (self.enabled and self.armed and self.in_phase and e_sigma >= self.delta_sigma
                and e_d <= self.delta_d):
            if not self.at_closest:
                return self.STOP
            if e_d >= self.best:  # moving away again: the previous sample was the closest
                return self.STOP_BEFORE
            self.best = e_d
        elif self.best < math.inf:  # left the ball (or σ fell below its floor) after entering
            return self.STOP_BEFORE
        return self.GO


def end_phase(demo: np.ndarray, delta_d: float, fraction: float | None,
              past_visits: bool = True) -> float | None:
    """The demo sample index from which the end test is in phase (:class:`EndTest`
    ``phase_at``; None: always), for a demonstration ``demo`` (T, d) whose stopping radius is
    ``delta_d`` (demo units).

    A fixed ``fraction`` of the demo is not enough for a demonstration that passes by its own
    end point before the end — a word whose last stroke starts where an earlier one passed, a
    sequence of shapes crossing its last one, a small last loop that starts at the end point —:
    a rollout passing there would stop. With ``past_visits`` such a pass is found on the demo
    itself: a sample within the arming radius 2 δ_d of the end point whose remaining path is
    longer than 2 d + δ_d (d its distance to the end: the rest is no approach but a detour).
    If one lies past ``fraction``, the test is in phase only from the demo's farthest sample
    from its end after the last such pass, so the tracked progress, not the place, tells a
    pass from the arrival. A demo without such a pass past ``fraction`` keeps ``fraction``.

    >>> t = np.linspace(0.0, 1.0, 101)
    >>> line = np.c_[t, np.zeros_like(t)]                     # no earlier pass
    >>> end_phase(line, 0.05, 0.9)
    90.0
    >>> there_and_back = np.vstack([line, line[::-1][1:], line[1:]])   # passes its end twice
    >>> end_phase(there_and_back, 0.05, 0.3)                  # from its far end, sample 200
    200.0
    """
    if fraction is None:
        return None
    fixed = float(fraction) * (len(demo) - 1)
    if not past_visits:
        return fixed
    d = np.linalg.norm(demo - demo[-1], axis=1)
    steps = np.linalg.norm(np.diff(demo, axis=0), axis=1)
    rest = np.concatenate([np.cumsum(steps[::-1])[::-1], [0.0]])   # path left after each sample
    passes = np.flatnonzero((d <= 2.0 * delta_d) & (rest > 2.0 * d + delta_d))
    if not len(passes) or passes[-1] < fixed:
        return fixed
    last = int(passes[-1])
    return max(fixed, float(last + 1 + np.argmax(d[last + 1:])))


def approach_end(path: np.ndarray, end: np.ndarray, room: int) -> np.ndarray:
    """The samples (n, d) that finish a stopped rollout: a straight approach from the path's
    last sample to the ``end`` point, spaced like the path's last few steps, ``end`` itself
    the last of them; at most ``room`` samples (0: none).

    The stopping rule stops within δ_d of the end point, at the closest approach; the
    continuation then ends where the demonstration ends instead of up to δ_d short of it.

    >>> approach_end(np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([3.0, 0.0]), room=5).tolist()
    [[2.0, 0.0], [3.0, 0.0]]
    """
    path, end = np.asarray(path, float), np.asarray(end, float)
    gap = math.dist(path[-1], end)
    if room <= 0 or gap == 0.0:
        return np.empty((0, path.shape[1]))
    steps = np.linalg.norm(np.diff(path[-6:], axis=0), axis=1)
    step = float(np.median(steps)) if len(steps) else gap
    n = min(room, max(1, int(round(gap / step)) if step > 0 else 1))
    t = np.arange(1, n + 1) / n
    return path[-1] + t[:, None] * (end - path[-1])


def land(last_prompt, positions, stds, pos_var, end, room: int):
    """A converged prediction finished on ``end`` (rollout.approach_end); the samples added
    carry the last predicted sample's std and positional variance."""
    extra = approach_end(np.vstack([last_prompt[None], positions]), end, room)
    return (np.vstack([positions, extra]), np.vstack([stds, np.repeat(stds[-1:], len(extra), axis=0)]),
            np.concatenate([pos_var, np.repeat(pos_var[-1:], len(extra))]))
def prompt_noise(points: np.ndarray, reference: np.ndarray) -> float:
    """Sample noise std (per coordinate) of ``points`` (k, d) beyond the roughness of the
    smooth ``reference`` it was matched to (both in the demo frame): i.i.d. noise of std σ
    adds 6σ² per coordinate to the variance of second differences. Compared per unit of
    step length squared, so a prompt drawn at another pace is judged alike."""
    def rough(x):
        if len(x) < 4:
            return 0.0, 0.0
        d1 = np.linalg.norm(np.diff(x, axis=0), axis=1)
        d2 = np.sum(np.diff(x, 2, axis=0) ** 2, axis=1)
        return float(np.mean(d2)), float(np.median(d1))
    rp, sp = rough(points)
    rr, sr = rough(reference)
    if sp <= 0 or sr <= 0:
        return 0.0
    excess = rp - rr * (sp / sr) ** 4   # curvature part scales with step⁴
    return float(np.sqrt(max(excess, 0.0) / 12.0))
def denoise(local: np.ndarray, reference: np.ndarray, spec) -> tuple[np.ndarray, float]:
    """Savitzky–Golay smoothing of a prompt whose sample noise exceeds ``spec["threshold"]``
    of its step length (exact or clean prompts are left exactly as they are)."""
    if not spec:
        return local, 0.0
    sigma = prompt_noise(local, reference)
    step = float(np.median(np.linalg.norm(np.diff(local, axis=0), axis=1)))
    if step <= 0 or sigma <= spec["threshold"] * step:
        return local, sigma
    n = min(int(spec["window"]) | 1, len(local) - (1 - len(local) % 2))
    if n <= spec["order"]:
        return local, sigma
    return savgol_filter(local, n, int(spec["order"]), axis=0, mode="interp"), sigma
def resample_like(points: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Resample ``points`` (k, d) to ``len(reference)`` samples at the same arc-length
    fractions as ``reference``'s samples: the curve keeps its shape and takes on the
    reference's pace (the correspondence Procrustes alignment matched them by)."""
    s_ref, s_pts = arc_length(reference), arc_length(points)
    u = s_ref / s_ref[-1] * s_pts[-1]
    return np.stack([np.interp(u, s_pts, points[:, j]) for j in range(points.shape[1])], axis=1)
def retime(start, positions, stds, pos_var, rate):
    """A rollout at the demo's pace -> the prompt's pace (``rate`` samples per demo sample).
    Index 0 is the prompt's last point; predicted step h sits at demo time h."""
    H = len(positions)
    n = int(np.floor(H * rate + 1e-9))
    if H == 0 or n == 0:
        return positions[:0], stds[:0], pos_var[:0]
    t = np.arange(1, n + 1) / rate
    idx = np.arange(H + 1)
    path = np.vstack([start, positions])
    out = np.stack([np.interp(t, idx, path[:, j]) for j in range(path.shape[1])], axis=1)
    sd = np.stack([np.interp(t, idx[1:], stds[:, j]) for j in range(stds.shape[1])], axis=1)
    # pos_var holds per-step increments of a cumulative variance: interpolate the cumulative
    cum = np.concatenate([[0.0], np.cumsum(pos_var)])
    return out, sd, np.diff(np.concatenate([[0.0], np.interp(t, idx, cum)]))
