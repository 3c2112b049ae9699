"""The teleoperation link: a lossy, delayed channel, the watchdog that decides it is lost, and
a channel-only simulation of the two (no physics) for false-alarm statistics."""

from __future__ import annotations

import heapq
import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from p2a.sim.takeover.settings import WatchdogSettings as _DOG

__all__ = ["Packet", "Channel", "Watchdog", "LinkRun", "simulate_link"]


@dataclass(order=True)
class Packet:
    """One command: arrives at ``arrival``; ``seq`` orders them; ``nu`` is (d,) m/s (master).

    ``sent`` is the sender's time stamp; ``done`` marks the operator's end-of-stream message."""

    arrival: float
    seq: int
    sent: float = field(compare=False)
    nu: np.ndarray = field(compare=False)
    done: bool = field(default=False, compare=False)

    @property
    def valid(self) -> bool:
        """Whether the payload is usable (finite velocities, or an end-of-stream message)."""
        return self.done or bool(np.all(np.isfinite(self.nu)))


class Channel:
    """A lossy, delayed one-way link that can be cut.

    Args:
        latency: one-way delay, s.
        jitter: uniform extra delay in [0, jitter], s (packets may arrive out of order).
        loss: probability that a packet is dropped.
        cut_time: from this time on nothing gets through (None: never cut).
        seed: random seed.
        corrupt: probability that a delivered packet's payload is NaN (a faulty sender);
            drawn from its own random stream, so it does not change which packets are lost.

    Example:
        >>> ch = Channel(latency=0.05, loss=0.0, cut_time=1.0)
        >>> ch.send(0.0, [0.1, 0.0]); ch.send(1.2, [0.1, 0.0])
        >>> [p.seq for p in ch.receive(0.5)], ch.receive(2.0)
        ([0], [])
    """

    def __init__(self, latency: float = 0.05, jitter: float = 0.0, loss: float = 0.0,
                 cut_time: float | None = None, seed: int = 0, corrupt: float = 0.0) -> None:
        if latency < 0 or jitter < 0 or not 0.0 <= loss < 1.0 or not 0.0 <= corrupt <= 1.0:
            raise ValueError("channel needs latency >= 0, jitter >= 0, 0 <= loss < 1 and "
                             "0 <= corrupt <= 1")
        self.latency, self.jitter, self.loss = float(latency), float(jitter), float(loss)
        self.corrupt = float(corrupt)
        self.cut_time = None if cut_time is None else float(cut_time)
        self._rng = np.random.default_rng(seed)
        self._bad = np.random.default_rng([int(seed), 1])
        self._queue: list[Packet] = []
        self._seq = 0
        self.sent = self.dropped = self.delivered = 0

    def cut(self, t: float) -> None:
        """Cut the link at time ``t`` (packets sent from then on are lost)."""
        self.cut_time = float(t)

    def send(self, t: float, nu, done: bool = False) -> None:
        """Send a velocity command (or, with ``done``, the end-of-stream message) at time ``t``."""
        seq, self._seq = self._seq, self._seq + 1
        self.sent += 1
        if (self.cut_time is not None and t >= self.cut_time) or self._rng.random() < self.loss:
            self.dropped += 1
            return
        delay = self.latency + (self._rng.uniform(0, self.jitter) if self.jitter else 0.0)
        nu = np.asarray(nu, float)
        if self.corrupt and self._bad.random() < self.corrupt:
            nu = np.full_like(nu, np.nan)
        heapq.heappush(self._queue, Packet(t + delay, seq, t, nu, bool(done)))

    def receive(self, t: float) -> list[Packet]:
        """Packets that have arrived by time ``t`` (in arrival order)."""
        out = []
        while self._queue and self._queue[0].arrival <= t + 1e-12:
            out.append(heapq.heappop(self._queue))
        self.delivered += len(out)
        return out


class Watchdog:
    """Declares the link lost after a silence longer than its timeout.

    Armed by :meth:`arm` (a link that never delivers is noticed after ``connect_timeout``);
    after each packet the silence allowed is :attr:`timeout`. With ``adaptive`` the timeout
    is learnt from the packets: a silence longer than (m + 1)·P + J needs m + 1 lost packets
    in a row (P the send period, J the spread of one-way delays), which happens with
    probability p^(m + 1) for a loss rate p. The watchdog bounds p from above (95 % Wilson
    bound on the share of sequence numbers missing: a few packets must not make it
    optimistic), takes P as the median send period and J as the range of arrival − sent
    stamps (clock offsets cancel), and the smallest m with p^(m + 1) ≤ ``false_alarm``.
    (A median or MAD of inter-arrival times does not see this tail: it is made by runs of
    losses.) The result is kept within
    [``timeout``, ``max_timeout``]. Until ``min_packets`` packets have been seen the silence
    allowed is ``connect_timeout`` (without ``adaptive``: ``timeout`` once connected).

    A firing can be taken back: :meth:`recover` (packets came back before the takeover
    committed) logs it as a false alarm and re-arms. :meth:`disarm` ends the watch (the
    operator said it finished).

    Example:
        >>> w = Watchdog(timeout=0.2, connect_timeout=1.0, adaptive=False); w.arm(0.0)
        >>> w.check(0.5), w.check(1.01)          # no packet yet: a dead link is noticed
        (False, True)
        >>> w.recover(1.2); w.feed(1.2); w.check(1.3), w.check(1.41), w.false_alarms
        (False, True, 1)
    """

    # the defaults are the scenario setting's (p2a.sim.takeover.settings.WatchdogSettings)
    def __init__(self, timeout: float = _DOG.timeout, connect_timeout: float | None = _DOG.connect_timeout,
                 adaptive: bool = _DOG.adaptive, false_alarm: float = _DOG.false_alarm,
                 max_timeout: float = _DOG.max_timeout, window: int = _DOG.window,
                 min_packets: int = _DOG.min_packets) -> None:
        if not timeout > 0:
            raise ValueError("watchdog timeout must be positive")
        if not 0.0 < false_alarm < 1.0:
            raise ValueError("watchdog false_alarm must be in (0, 1)")
        self.floor = float(timeout)
        self.connect_timeout = self.floor if connect_timeout is None else float(connect_timeout)
        self.max_timeout = max(float(max_timeout), self.floor)
        self.adaptive, self.false_alarm = bool(adaptive), float(false_alarm)
        self.min_packets = int(min_packets)
        self._stats: deque = deque(maxlen=int(window))
        self._learnt = self.floor
        self.last: float | None = None
        self.connected = False
        self.armed = False
        self.fired_at: float | None = None
        self.timeout_at_fire: float | None = None
        self.events: list[dict] = []     # one per firing: t, silence, timeout, recovered_at

    @property
    def timeout(self) -> float:
        """The silence allowed now, s."""
        if not self.adaptive:
            return self.floor if self.connected else self.connect_timeout
        return self._learnt if len(self._stats) >= self.min_packets else self.connect_timeout

    @property
    def deadline(self) -> float:
        """Time after which :meth:`check` fires (inf when not armed or already fired)."""
        if self.last is None or not self.armed or self.fired_at is not None:
            return math.inf
        return self.last + self.timeout

    @property
    def false_alarms(self) -> int:
        """Firings taken back by :meth:`recover`."""
        return sum(e["recovered_at"] is not None for e in self.events)

    def arm(self, t: float) -> None:
        """Start watching at time ``t``."""
        self.armed, self.last = True, float(t)

    def disarm(self) -> None:
        """Stop watching (the stream ended on purpose)."""
        self.armed = False

    def feed(self, t: float, seq: int | None = None, sent: float | None = None) -> None:
        """A valid packet arrived at ``t`` (its sequence number and send stamp, if known)."""
        if not self.armed and self.last is None:
            self.armed = True
        self.last, self.connected = float(t), True
        if seq is not None and sent is not None:
            self._stats.append((int(seq), float(sent), float(t)))
            if self.adaptive and len(self._stats) >= self.min_packets:
                self._learnt = self._estimate()

    def _estimate(self) -> float:
        s = np.array(sorted(self._stats))
        seq, sent, arrival = s[:, 0], s[:, 1], s[:, 2]
        dseq = np.diff(seq)
        ok = dseq > 0
        if not np.any(ok):
            return self._learnt
        period = float(np.median(np.diff(sent)[ok] / dseq[ok]))
        span = int(seq[-1] - seq[0]) + 1
        p = _loss_upper_bound(span - len(np.unique(seq)), span)
        runs = max(1, math.ceil(math.log(self.false_alarm) / math.log(p)))
        delay = arrival - sent
        n = len(delay)
        spread = float(delay.max() - delay.min()) * ((n + 1) / (n - 1) if n > 1 else 1.0)
        return min(max(runs * period + spread, self.floor), self.max_timeout)

    def check(self, t: float) -> bool:
        """True (until :meth:`recover`) once armed and silent for longer than the timeout."""
        if self.fired_at is None and t > self.deadline:
            self.fired_at = float(t)
            self.timeout_at_fire = self.timeout
            self.events.append(dict(t=float(t), silence=float(t - self.last),
                                    timeout=self.timeout, recovered_at=None))
        return self.fired_at is not None

    def recover(self, t: float) -> None:
        """Packets are back at ``t`` after a firing: log the false alarm and watch again."""
        if self.fired_at is not None:
            self.events[-1]["recovered_at"] = float(t)
            self.fired_at = None
        self.last = float(t)


def _loss_upper_bound(lost: int, n: int, z: float = 1.645) -> float:
    """One-sided 95 % Wilson upper bound of a loss rate seen as ``lost`` of ``n``."""
    p, z2 = lost / n, z * z
    centre = p + z2 / (2 * n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return min((centre + half) / (1 + z2 / n), 1 - 1e-9)


@dataclass
class LinkRun:
    """What one channel-only run saw (times in s; None where it did not happen)."""

    false_alarms: int          # firings while the link was up
    recovered: int             # firings taken back because packets returned before commit
    fired_at: float | None     # the firing that committed a takeover
    committed_at: float | None
    takeover_true: bool        # the committed takeover happened after the cut
    detection_delay: float | None   # committed firing − cut time
    timeout_at_fire: float | None


def simulate_link(duration: float, cut_time: float | None, period: float = 0.05,
                  channel: dict | None = None, watchdog: dict | None = None,
                  commit_delay: float = 0.03, step: float = 1e-3) -> LinkRun:
    """The link of the passive takeover without physics: an operator sends every ``period``
    s for ``duration`` s, then end-of-stream messages; the watchdog is checked on the
    ``step`` grid as in the 1 kHz loop; a firing commits a takeover ``commit_delay`` s later
    unless a packet arrives first (then it is recovered, as in the scenario).

    Example:
        >>> r = simulate_link(7.0, 7.0, channel=dict(latency=0.05, jitter=0.1, loss=0.05))
        >>> r.false_alarms, r.takeover_true, 0.2 < r.detection_delay < 0.5
        (0, True, True)
    """
    ch = Channel(cut_time=cut_time, **(channel or {}))
    n = int(math.floor(duration / period + 1e-9)) + 1
    for k in range(n):
        ch.send(k * period, [0.0, 0.0])
    for k in range(n, n + 5):
        ch.send(k * period, [0.0, 0.0], done=True)
    packets = ch.receive(math.inf)
    dog = Watchdog(**(watchdog or {}))
    dog.arm(0.0)
    cut = math.inf if cut_time is None else cut_time
    false_alarms = 0
    i = 0
    while True:
        pkt = packets[i] if i < len(packets) else None
        seen = math.inf if pkt is None else math.ceil(pkt.arrival / step - 1e-9) * step
        fire = (math.floor(dog.deadline / step + 1e-9) * step + step
                if math.isfinite(dog.deadline) else math.inf)
        if fire < seen:
            dog.check(fire)
            false_alarms += fire < cut
            if seen <= fire + commit_delay:
                dog.recover(seen)
                continue
            return LinkRun(false_alarms, dog.false_alarms, fire, fire + commit_delay,
                           fire >= cut, fire - cut if fire >= cut else None, dog.timeout_at_fire)
        if pkt is None:
            break
        if pkt.done:
            dog.disarm()
        elif pkt.valid:
            dog.feed(seen, pkt.seq, pkt.sent)
        i += 1
    return LinkRun(false_alarms, dog.false_alarms, None, None, False, None, None)
