"""The operators: the remote operator streaming velocities, the hand dragging the pen, and
release detection. The link they talk over (channel, watchdog) is :mod:`p2a.sim.network.link`."""

from __future__ import annotations

import numpy as np

from p2a.sim.network.link import Channel, Packet, Watchdog

__all__ = ["Channel", "Packet", "Watchdog", "TeleOperator", "RemoteLink", "HandDrag",
           "ReleaseDetector"]

#: s: the simulation's times are sums of 1 ms steps, so a time on the 50 ms sample grid
#: comes out a few ulps off it; comparisons on that grid allow this much, so that which
#: sample the operator uses does not depend on how the clock's rounding fell
GRID_TOLERANCE = 1e-9


class TeleOperator:
    """A remote operator tracing an intended path (K, d) — on the board (d = 2) or in the
    space above it (d = 3, board frame u, v, h) — sampled every ``dt``.

    At each 20 Hz tick the operator sends a master-side velocity
    ν = (v_ref + k_fb (p_ref − p_seen)) / γ, where v_ref is the chord velocity to the next
    sample of the path (so that executing it for one period lands on that sample) and
    ``p_seen`` is the pen position seen on the (delayed) video, compared with where the pen
    was meant to be one round trip earlier; the robot executes γ ν.
    ``speed`` scales the drawing speed.

    Example:
        >>> op = TeleOperator([[0.0, 0.0], [0.01, 0.0], [0.02, 0.0]], dt=0.05, gain=10.0)
        >>> op.command(0.05, [0.01, 0.0]).round(4).tolist()
        [0.02, 0.0]
    """

    def __init__(self, path, dt: float = 0.05, gain: float = 10.0, feedback: float = 2.0,
                 speed: float = 1.0) -> None:
        self.path = np.asarray(path, float)
        self.dt = float(dt) / float(speed)
        self.gain = float(gain)
        self.feedback = float(feedback)
        chord = np.diff(self.path, axis=0) / self.dt
        self.vel = np.vstack([chord, np.zeros((1, self.path.shape[1]))])

    @property
    def duration(self) -> float:
        return (len(self.path) - 1) * self.dt

    def reference(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Where the operator means the pen to be at time ``t``, and how fast (each (2,))."""
        x = float(np.clip(t / self.dt, 0, len(self.path) - 1))
        if abs(x - round(x)) * self.dt <= GRID_TOLERANCE:    # on the grid: that sample's segment
            x = float(round(x))
        i = min(int(x), len(self.path) - 2)
        s = x - i
        p = (1 - s) * self.path[i] + s * self.path[i + 1]
        v = self.vel[i] if x < len(self.path) - 1 else self.vel[-1]
        return p, v

    def command(self, t: float, p_seen, lag: float = 0.0) -> np.ndarray:
        """Master velocity ν (2,) at time ``t`` given the seen pen position (2,).

        ``lag``: the round trip (command latency + video delay) the operator allows for,
        i.e. ``p_seen`` is compared with where the pen was meant to be ``lag`` s ago."""
        _, v = self.reference(t)
        p_then, _ = self.reference(t - lag)
        return (v + self.feedback * (p_then - np.asarray(p_seen, float)[:len(v)])) / self.gain


class RemoteLink:
    """Both ends of a teleoperation, one call each per control step: the operator sending
    over the channel (:meth:`send`, at the sample ticks) and the robot taking what arrives
    (:meth:`receive`), fed to the watchdog. Shared by the passive and the spatial takeover.

    ``done_time``: how long after the drawing the operator keeps sending "finished"
    (None: from then on); ``ttl``: a received command is used for at most this long.

    Example:
        >>> op = TeleOperator([[0.0, 0.0], [0.01, 0.0], [0.02, 0.0]], dt=0.05)
        >>> link = RemoteLink(op, Channel(latency=0.0, jitter=0.0, loss=0.0), Watchdog(), 0.0, 0.1)
        >>> link.send(0.0, [0.0, 0.0]); link.receive(0.0, 0)
        False
        >>> link.live(0.0), link.velocity(0.0).round(3).tolist()
        (True, [0.2, 0.0])
    """

    def __init__(self, op: TeleOperator, channel: Channel, watchdog: Watchdog, t_start: float,
                 ttl: float, done_time: float | None = None) -> None:
        self.op, self.channel, self.watchdog = op, channel, watchdog
        self.t_start, self.ttl, self.done_time = float(t_start), float(ttl), done_time
        self.cmd: Packet | None = None
        self.first_step: int | None = None     # the control step the first command arrived
        self.rejected = 0
        self.finished = False
        self._last_seq = -1
        self._seen: list = []

    def send(self, t: float, pen) -> None:
        """The operator, watching the pen (as delayed as the channel), sends the next command,
        or "finished" once the drawing is over."""
        self._seen.append((t, np.asarray(pen, float)))
        delay = self.channel.latency
        p_seen = next((p for (ts, p) in reversed(self._seen) if ts <= t - delay + GRID_TOLERANCE),
                      self._seen[0][1])
        since = t - self.t_start
        if since <= self.op.duration + GRID_TOLERANCE:
            self.channel.send(t, self.op.command(since, p_seen, lag=2 * delay))
        elif self.done_time is None or since <= self.op.duration + self.done_time:
            self.channel.send(t, np.zeros(self.op.path.shape[1]), done=True)

    def receive(self, t: float, step: int) -> bool:
        """Take the packets arrived by ``t`` (control step ``step``); True when the operator
        is back after the watchdog fired (a pending takeover must be dropped)."""
        dog, back = self.watchdog, False
        for pkt in self.channel.receive(t):
            if not pkt.valid:
                self.rejected += 1
                continue
            if dog.fired_at is not None:      # back before the takeover committed
                dog.recover(t)
                back = True
            if pkt.done:
                self.finished = True
                dog.disarm()
                continue
            dog.feed(t, pkt.seq, pkt.sent)
            if pkt.seq > self._last_seq:
                self.cmd, self._last_seq = pkt, pkt.seq
            if self.first_step is None:
                self.first_step = step
        return back

    def live(self, t: float) -> bool:
        """A fresh command is in hand and the watchdog has not fired."""
        return (self.watchdog.fired_at is None and self.cmd is not None
                and t - self.cmd.arrival <= self.ttl)

    def velocity(self, t: float) -> np.ndarray:
        """The robot-side velocity γ ν of the live command (zero when not live)."""
        return self.op.gain * self.cmd.nu if self.live(t) else np.zeros(self.op.path.shape[1])

    @property
    def progress(self) -> int:
        """The index of the intended path the last command was sent from (0: none yet)."""
        return 0 if self.cmd is None else int(round((self.cmd.sent - self.t_start) / self.op.dt))


class HandDrag:
    """A hand pulling the pen tip along a path (K, 2) (board frame), then letting go; a path
    (K, 3) also lifts the pen (u, v, h: :meth:`height`), between strokes.

    The hand is a spring–damper to a point moving along the path: F = k (p_ref − p) +
    d (v_ref − v), clipped to ``max_force``; zero after ``release_time``.

    Example:
        >>> hand = HandDrag([[0.0, 0.0], [0.01, 0.0]], dt=0.05, release_time=1.0)
        >>> hand.force(2.0, [0.0, 0.0], [0.0, 0.0]).tolist()
        [0.0, 0.0]
    """

    def __init__(self, path, dt: float = 0.05, release_time: float | None = None,
                 stiffness: float = 400.0, damping: float = 20.0, max_force: float = 20.0,
                 speed: float = 1.0) -> None:
        self.op = TeleOperator(path, dt, gain=1.0, feedback=0.0, speed=speed)
        self.release_time = self.op.duration if release_time is None else float(release_time)
        self.k, self.d, self.max_force = float(stiffness), float(damping), float(max_force)

    def force(self, t: float, p, v) -> np.ndarray:
        """Planar force (2,) N on the pen at time ``t`` for pen position / velocity (2,)."""
        if t >= self.release_time:
            return np.zeros(2)
        p_r, v_r = self.op.reference(t)
        p_r, v_r = p_r[:2], v_r[:2]
        f = self.k * (p_r - np.asarray(p)[:2]) + self.d * (v_r - np.asarray(v)[:2])
        n = float(np.hypot(*f))
        return f if n <= self.max_force else f * (self.max_force / n)


    def height(self, t: float) -> float:
        """How high above the board the hand holds the pen at time ``t`` (m): the path's h
        for a path (K, 3) with the pen lifted between strokes, else 0."""
        p_r, _ = self.op.reference(t)
        return float(p_r[2]) if len(p_r) > 2 else 0.0


class ReleaseDetector:
    """Detects the operator letting go from the estimated external force on the pen.

    τ_ext = M q̈ + h − τ (q̈ by finite differences), F_ext = (Jᵀ)⁺ τ_ext, low-pass filtered;
    the pen is *held* once |F_xy| > ``hold_force`` and *released* when it stays below
    ``release_force`` for ``dwell`` seconds.

    Example:
        >>> det = ReleaseDetector(dt=1e-3)
        >>> det.held, det.released_at
        (False, None)
    """

    def __init__(self, dt: float = 1e-3, hold_force: float = 1.0, release_force: float = 0.3,
                 dwell: float = 0.03, cutoff_hz: float = 30.0) -> None:
        self.dt = float(dt)
        self.on, self.off, self.dwell = float(hold_force), float(release_force), float(dwell)
        self.alpha = 1.0 - np.exp(-2 * np.pi * cutoff_hz * self.dt)
        self.force = np.zeros(3)
        self.held = False
        self.released_at: float | None = None
        self._below = 0.0
        self._prev = None

    def hold(self) -> None:
        """The hand is known to hold the pen (it lifts it between strokes, the planar force
        falling away): no release counts now.

        >>> det = ReleaseDetector(); det.hold(); det.held
        True
        """
        self.held, self._below = True, 0.0

    def update(self, t: float, M, J, h, dq, tau_applied, planar_axes) -> bool:
        """Feed one control step (the model at the step's start and the torque applied during
        it); returns True once the release has been detected.

        The acceleration over a step is only known at the next one, so each call closes the
        previous step: τ_ext,k−1 = M_k−1 (q̇_k − q̇_k−1)/dt + h_k−1 − τ_k−1.
        ``planar_axes`` (3, 2): world directions of the board's u, v axes.
        """
        if self._prev is not None:
            M0, J0, h0, dq0, tau0 = self._prev
            tau_ext = M0 @ ((dq - dq0) / self.dt) + h0 - tau0
            f = np.linalg.lstsq(J0[:3].T, tau_ext, rcond=None)[0]
            self.force += self.alpha * (f - self.force)
        self._prev = (M, J, h, np.array(dq), np.array(tau_applied))
        f_xy = float(np.linalg.norm(self.force @ planar_axes))
        if not self.held:
            self.held = f_xy > self.on
        elif self.released_at is None:
            self._below = self._below + self.dt if f_xy < self.off else 0.0
            if self._below >= self.dwell:
                self.released_at = float(t)
        return self.released_at is not None
