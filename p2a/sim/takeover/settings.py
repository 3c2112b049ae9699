"""The settings of the takeover: how a default and its rule are written, the blocks every
scenario shares, and the one check that a scenario's settings go through.

A setting is one dataclass field (:func:`setting`): its default and the rule its value must
keep; the dataclass is also the Hydra schema (types checked at composition). A scenario's
schema (:mod:`p2a.sim.scenarios`) derives from :class:`TakeoverSettings` (or
:class:`OnBoardSettings`, :class:`LinkedSettings`); :func:`resolve_settings` merges overrides
into its defaults and checks every value, then the schema's own :meth:`~TakeoverSettings.
cross_check`; a bad one raises :class:`SettingError` (a ``ValueError``) naming the key and the
value, e.g. ``scenario.channel.loss=-0.1 must be in [0, 1)``.

Example:
    >>> resolve_settings(LinkedSettings, {"channel": {"loss": 0.1}})["channel"]["loss"]
    0.1
    >>> resolve_settings(LinkedSettings, {"channel": {"loss": -0.1}})
    Traceback (most recent call last):
    ...
    p2a.sim.takeover.settings.SettingError: scenario.channel.loss=-0.1 must be in [0, 1)
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import MISSING, asdict, dataclass, field, fields, is_dataclass

__all__ = ["SettingError", "TakeoverSettings", "OnBoardSettings", "LinkedSettings", "Gate",
           "Intended", "SpatialIntended", "Operator", "Channel", "WatchdogSettings", "Hand",
           "Release", "KeepDrawing", "setting", "nested", "rules_of", "resolve",
           "resolve_settings", "check_sim", "check_goals", "check", "number", "integer",
           "boolean", "choice", "vector", "optional", "text", "demo_name", "space_shape", "POSITIVE",
           "NONNEG", "FINITE", "FRACTION", "VEC2"]


class SettingError(ValueError):
    """A setting that is not allowed: ``key``, ``value`` and the rule it breaks."""

    def __init__(self, key: str, value, rule: str) -> None:
        self.key, self.value, self.rule = key, value, rule
        super().__init__(f"{key}={_show(value)} {rule}")


def _show(v) -> str:
    if isinstance(v, bool) or v is None:
        return {True: "true", False: "false", None: "null"}[v]
    if isinstance(v, (list, tuple)):
        return "[" + ",".join(_show(x) for x in v) + "]"
    if isinstance(v, str):
        return v
    return repr(v)


# ---------------------------------------------------------------------------- rules
# A rule takes a value and returns None (fine) or the phrase that completes "key=value ...".
Rule = Callable[[object], "str | None"]


def _fmt(x) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)


def number(lo=None, hi=None, lo_open: bool = False, hi_open: bool = False) -> Rule:
    """A finite real number in the interval given (bounds None: unbounded)."""
    if lo is not None and hi is not None:
        want = f"must be in {'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if hi_open else ']'}"
    elif lo is not None:
        want = f"must be {'>' if lo_open else '>='} {_fmt(lo)}"
    elif hi is not None:
        want = f"must be {'<' if hi_open else '<='} {_fmt(hi)}"
    else:
        want = "must be a finite number"

    def rule(v):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            return "must be a finite number" if lo is None and hi is None else want
        if lo is not None and (v < lo or (lo_open and v == lo)):
            return want
        if hi is not None and (v > hi or (hi_open and v == hi)):
            return want
        return None
    return rule


def integer(lo: int | None = None) -> Rule:
    want = "must be an integer" + ("" if lo is None else f" >= {lo}")

    def rule(v):
        if isinstance(v, bool) or not isinstance(v, int) or (lo is not None and v < lo):
            return want
        return None
    return rule


def boolean(v):
    return None if isinstance(v, bool) else "must be true or false"


def text(v):
    return None if isinstance(v, str) and v.strip() else "must be a non-empty string"


def choice(*options) -> Rule:
    def rule(v):
        return None if v in options else f"must be one of {', '.join(map(str, options))}"
    return rule


def vector(n: int, element: Rule | None = None) -> Rule:
    element = element or number()

    def rule(v):
        if not isinstance(v, (list, tuple)) or len(v) != n:
            return f"must be a list of {n} numbers"
        bad = [element(x) for x in v]
        bad = next((b for b in bad if b), None)
        return None if bad is None else f"must be a list of {n} numbers, each of which {bad}"
    return rule


def optional(rule: Rule) -> Rule:
    def opt(v):
        return None if v is None else rule(v)
    return opt


#: what a demonstration file may be (p2a.sim.takeover.setup.board_demo)
DEMO_SUFFIXES = (".csv", ".npy", ".pt")


def demo_name(v):
    """A rule: ``v`` names a bundled demo (:func:`p2a.datasets.demos.demo_names`), a word of
    the compound corpus (:func:`p2a.datasets.compound_corpus.compound_names`), a word written
    in strokes (``strokes_<text>``), or an existing file: a trajectory (``.csv`` / ``.npy``,
    :func:`p2a.datasets.demos.load_trajectory`), a drawing (``.csv`` with a ``stroke``
    column, :func:`p2a.datasets.drawings.load_drawing`) or a GeoGP checkpoint (``.pt``)."""
    from pathlib import Path

    from p2a.datasets.compound_corpus import compound_names
    from p2a.datasets.demos import demo_names

    names = demo_names()
    if not isinstance(v, str):
        return "must be a demo name or a file path"
    if v in names or v in compound_names(kinds="word"):
        return None
    if v.startswith("strokes_"):       # a word written in strokes (setup.WORD_PREFIX)
        return None if v[len("strokes_"):].strip() else "must name a word after strokes_, e.g. strokes_it"
    if Path(v).suffix.lower() in DEMO_SUFFIXES:
        return None if Path(v).is_file() else "names no file (a .csv or .npy trajectory, or a .pt checkpoint)"
    return (f"is not a bundled demo (choose from {', '.join(names)}), a word of "
            "p2a.datasets.compound_corpus (compound_names(kinds='word')) or a .csv / .npy / .pt file")


POSITIVE, NONNEG, FINITE = number(0, lo_open=True), number(0), number()
FRACTION = number(0, 1)
VEC2 = vector(2)


def space_shape(v):
    """A rule: ``v`` names a space curve of :mod:`p2a.datasets.space_corpus`."""
    from p2a.datasets.space_corpus import space_corpus_names

    names = space_corpus_names(kinds="space_curve")
    return None if v in names else f"is not a space curve of p2a.datasets.space_corpus ({', '.join(names)})"

# ---------------------------------------------------------------------------- defaults
# Each setting is one dataclass field holding its default and its rule, so a default lives
# in exactly one place: these classes are also the Hydra schemas of the apps' YAML files
# (p2a.sim.scenarios.registry.store_schemas), and their rules are read from them (rules_of).
def setting(default, rule: Rule | dict | None = None):
    """A dataclass field: ``default`` and the ``rule`` a value must keep (None: unchecked)."""
    if isinstance(default, (list, dict)):
        return field(default_factory=lambda: copy.deepcopy(default), metadata={"rule": rule})
    return field(default=default, metadata={"rule": rule})


def nested(cls, **defaults):
    """A dataclass field holding a ``cls`` built with ``defaults`` (its fields carry the rules)."""
    return field(default_factory=lambda: cls(**copy.deepcopy(defaults)))


def rules_of(cls) -> dict:
    """The nested dict of rules of a settings dataclass (what :func:`check` takes)."""
    out = {}
    for f in fields(cls):
        default = f.default_factory() if f.default_factory is not MISSING else f.default
        out[f.name] = rules_of(type(default)) if is_dataclass(default) else f.metadata.get("rule")
    return out


@dataclass
class Gate:
    """The tube gates the robot (:mod:`p2a.sim.takeover.gate`): slow down where the tube's half-width
    exceeds ``slow_fraction`` of the skill's size, hold where it exceeds ``max_fraction``."""

    level: float = setting(0.95, number(0, 1, lo_open=True, hi_open=True))
    slow_fraction: float = setting(0.15, POSITIVE)
    max_fraction: float = setting(0.3, POSITIVE)
    min_speed: float = setting(0.3, number(0, 1, lo_open=True))


@dataclass
class Intended:
    """The moved / rotated / scaled copy the operator means to draw (centroid to ``at``)."""

    scale: float = setting(0.8, POSITIVE)
    angle_deg: float = setting(25.0, FINITE)
    at: list[float] = setting([0.13, 0.0], VEC2)


@dataclass
class SpatialIntended:
    """The spatial copy: also tilted by ``tilt_deg`` about the board's u axis."""

    scale: float = setting(0.8, POSITIVE)
    angle_deg: float = setting(30.0, FINITE)
    tilt_deg: float = setting(20.0, FINITE)
    at: list[float] = setting([0.12, 0.0, 0.1], vector(3))


@dataclass
class Operator:
    """The teleoperator: gain γ, visual feedback (1/s), pace."""

    gain: float = setting(10.0, POSITIVE)
    feedback: float = setting(2.0, NONNEG)
    speed: float = setting(1.0, POSITIVE)


@dataclass
class Channel:
    """The lossy link: latency and jitter (s), loss and NaN-payload probabilities, seed."""

    latency: float = setting(0.05, NONNEG)
    jitter: float = setting(0.01, NONNEG)
    loss: float = setting(0.05, number(0, 1, hi_open=True))
    seed: int = setting(0, integer(0))
    corrupt: float = setting(0.0, FRACTION)


@dataclass
class WatchdogSettings:
    """:class:`p2a.sim.network.link.Watchdog`, armed from the start."""

    timeout: float = setting(0.2, POSITIVE)
    connect_timeout: float = setting(1.0, POSITIVE)
    adaptive: bool = setting(True, boolean)
    false_alarm: float = setting(1e-5, number(0, 1, lo_open=True, hi_open=True))
    max_timeout: float = setting(1.0, POSITIVE)
    window: int = setting(200, integer(2))
    min_packets: int = setting(3, integer(2))


@dataclass
class Hand:
    """The operator's hand dragging the arm (active scenario)."""

    stiffness: float = setting(400.0, NONNEG)
    damping: float = setting(20.0, NONNEG)
    max_force: float = setting(20.0, POSITIVE)
    speed: float = setting(1.0, POSITIVE)


@dataclass
class Release:
    """When the hand counts as let go: grip force thresholds (N) and dwell (s)."""

    hold_force: float = setting(1.0, POSITIVE)
    release_force: float = setting(0.3, NONNEG)
    dwell: float = setting(0.03, POSITIVE)


@dataclass
class KeepDrawing:
    """Told "keep drawing" (released before the library committed), the operator takes the
    pen again after ``regrab_delay`` s and draws on for ``extra_fraction`` of the skill, at
    most ``retries`` times; the arm stays compliant meanwhile."""

    retries: int = setting(0, integer(0))
    extra_fraction: float = setting(0.1, number(0, 1, lo_open=True))
    regrab_delay: float = setting(0.5, NONNEG)


@dataclass
class TakeoverSettings:
    """What every takeover scenario takes: sampling, the tube gate, the blend into the
    prediction, the start of the arm on the plan's head, holding and ramps, truncation and
    what to do with a path the arm cannot execute. A scenario's schema derives from it.

    >>> TakeoverSettings().gate.level, rules_of(TakeoverSettings)["truncate"](0)
    (0.95, 'must be an integer >= 1')
    """

    sample_dt: float = setting(0.05, POSITIVE)    # 20 Hz: commands, measured prompt, prediction
    gate: Gate = nested(Gate)
    blend_samples: int = setting(10, integer(1))  # the held pose blends into the prediction
    # the arm starts once this many predicted samples are planned and checked; the rest is
    # planned while it draws them (0: wait for the whole plan; p2a.sim.takeover.continuation)
    head_samples: int = setting(16, integer(0))
    hold_time: float = setting(1.0, NONNEG)       # s to hold when there is nothing to execute
    ramp: float = setting(0.3, NONNEG)            # s to start from / come to rest
    truncate: int | None = setting(None, optional(integer(1)))  # execute at most this many (tests)
    # the arm takes over only from a measured prompt of at least this many samples (the model
    # predicts from 3, with a tube too wide to steer by so early)
    min_prompt: int = setting(10, integer(3))
    # a path the arm cannot execute: "prefix" (then hold) or "refuse"
    infeasible: str = setting("prefix", choice("prefix", "refuse"))

    @classmethod
    def cross_check(cls, sc: dict, prefix: str) -> None:
        """The rules between settings (each value has passed its own rule already); a
        schema that adds some overrides this and calls ``super().cross_check`` first."""
        g = sc["gate"]
        if g["slow_fraction"] > g["max_fraction"]:
            raise SettingError(f"{prefix}.gate.slow_fraction", g["slow_fraction"],
                               f"must not exceed gate.max_fraction={g['max_fraction']:g}")


@dataclass
class OnBoardSettings(TakeoverSettings):
    """A takeover drawn on the board: the demonstration drawn first or not, the operator's
    moved copy, and a checkpoint to load the skill(s) from instead of fitting."""

    draw_demo: bool = setting(True, boolean)
    intended: Intended = nested(Intended)
    # load the skill(s) from this checkpoint instead of fitting
    checkpoint: str | None = setting(None, optional(text))


@dataclass
class LinkedSettings(TakeoverSettings):
    """A teleoperated takeover: the operator, the lossy channel, when it is cut, the watchdog
    and how long a received command is used."""

    operator: Operator = nested(Operator)
    channel: Channel = nested(Channel)
    # the link is cut after this fraction of the drawing time (null: never)
    cut_fraction: float | None = setting(0.4, optional(FRACTION))
    watchdog: WatchdogSettings = nested(WatchdogSettings)
    command_ttl: float = setting(0.1, POSITIVE)   # a received command is used this long (s)


_SIM_RULES = dict(
    gui=boolean, realtime=boolean, dt=number(0, 0.01, lo_open=True), threads=optional(integer(1)),
    board=dict(centre=vector(3), size=vector(2, POSITIVE), margin=NONNEG, touch_tolerance=POSITIVE),
    robot=dict(pen_offset=POSITIVE, joint_noise=NONNEG, seed=integer(0), model_every=integer(1),
               model_tolerance=NONNEG),
    controller=dict(K=vector(6, NONNEG), D=vector(6, NONNEG), K_null=NONNEG, D_null=NONNEG,
                    backend=choice("torch", "numpy")),
    compliant=dict(K=vector(6, NONNEG), D=vector(6, NONNEG)),
    ink_spacing=POSITIVE, settle=NONNEG, travel=dict(lift=POSITIVE, speed=POSITIVE),
    safety=dict(saturation_ms=POSITIVE, stop_time=number(0.002, lo_open=False)),
    reach=dict(tolerance=POSITIVE, joint_margin=NONNEG, spacing=POSITIVE, min_singular=NONNEG),
)
_GOAL_RULES = dict(ink_error_mm=optional(POSITIVE), path_error_mm=optional(POSITIVE),
                   tracking_rms_mm=optional(POSITIVE),
                   takeover_latency_ms=optional(POSITIVE), ink_coverage=optional(number(0, 1)),
                   coverage_tolerance_mm=POSITIVE, stray_ink_mm=optional(POSITIVE))



# ---------------------------------------------------------------------------- checking
def check(values: dict, rules: dict, prefix: str) -> None:
    """Check a nested dict of values against a nested dict of rules (None: not checked)."""
    for key, v in values.items():
        name = f"{prefix}.{key}" if prefix else key
        if key not in rules:
            raise SettingError(name, v, f"is not a setting (known: {', '.join(sorted(rules))})")
        rule = rules[key]
        if isinstance(rule, dict):
            if not isinstance(v, dict):
                raise SettingError(name, v, f"must be a mapping of {', '.join(sorted(rule))}")
            check(v, rule, name)
        elif rule is not None:
            problem = rule(v)
            if problem:
                raise SettingError(name, v, problem)


def resolve(defaults: dict, overrides, prefix: str, rules: dict | None = None) -> dict:
    """The defaults with ``overrides`` merged in (nested dicts merged key by key, or only the
    blocks that ``rules`` has nested rules for: a free mapping such as a library is replaced
    whole); unknown keys raise :class:`SettingError`. Values are not checked here (see
    :func:`check`)."""
    overrides = dict(overrides or {})
    out = {}
    for key, v in overrides.items():
        if key not in defaults:
            raise SettingError(f"{prefix}.{key}", v,
                               f"is not a setting (known: {', '.join(sorted(defaults))})")
    for key, d in defaults.items():
        v = overrides.get(key, d)
        block = rules is None or isinstance(rules.get(key), dict)
        if isinstance(d, dict) and isinstance(v, dict) and block:
            unknown = sorted(set(v) - set(d))
            if unknown:
                raise SettingError(f"{prefix}.{key}.{unknown[0]}", v[unknown[0]],
                                   f"is not a setting (known: {', '.join(sorted(d))})")
            v = {**d, **v}
        out[key] = v
    return out

def resolve_settings(schema, overrides=None, prefix: str = "scenario") -> dict:
    """The settings of ``schema`` (a settings dataclass) with ``overrides`` merged in, every
    value checked against its field's rule and then by ``schema.cross_check``: the one check
    of a scenario's settings.

    >>> try:
    ...     resolve_settings(TakeoverSettings, {"gate": {"slow_fraction": 0.5}})
    ... except SettingError as e:
    ...     print(e)
    scenario.gate.slow_fraction=0.5 must not exceed gate.max_fraction=0.3
    """
    rules = rules_of(schema)
    sc = resolve(asdict(schema()), overrides, prefix, rules)
    check(sc, rules, prefix)
    schema.cross_check(sc, prefix)
    return sc


def check_sim(values: dict, prefix: str = "sim") -> None:
    """Check world settings (a :class:`~p2a.sim.physics.world.WorldConfig` as a dict)."""
    check(values, _SIM_RULES, prefix)
    b = values.get("board", {})
    if min(b["size"]) / 2 - b["margin"] <= 0:
        raise SettingError(f"{prefix}.board.margin", b["margin"],
                           f"leaves no drawable area on a board of size {_show(b['size'])}")


def check_goals(values: dict, prefix: str = "goals") -> None:
    check(values, _GOAL_RULES, prefix)
