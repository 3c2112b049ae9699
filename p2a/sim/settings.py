"""Every setting of the takeover scenarios: its default and what values it may take.

:func:`resolve` merges overrides into the defaults and checks every value before anything is
simulated; a bad one raises :class:`SettingError` (a ``ValueError``) naming the key and the
value, e.g. ``scenario.channel.loss=-0.1 must be in [0, 1)``.

Example:
    >>> resolve_scenario("passive", {"channel": {"loss": 0.1}})["channel"]["loss"]
    0.1
    >>> resolve_scenario("passive", {"channel": {"loss": -0.1}})
    Traceback (most recent call last):
    ...
    p2a.sim.settings.SettingError: scenario.channel.loss=-0.1 must be in [0, 1)
"""

from __future__ import annotations

import math
from collections.abc import Callable

__all__ = ["SettingError", "PASSIVE", "ACTIVE", "SPATIAL", "SCENARIOS", "resolve", "resolve_scenario",
           "check_sim", "check_goals", "check", "number", "integer", "boolean", "choice",
           "vector", "optional", "text"]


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


def _demo_name(v):
    from p2a.data import demo_names

    names = demo_names()
    return None if v in names else f"is not a bundled demo (choose from {', '.join(names)})"


POSITIVE, NONNEG, FINITE = number(0, lo_open=True), number(0), number()
FRACTION = number(0, 1)
VEC2 = vector(2)

# ---------------------------------------------------------------------------- defaults
_COMMON = dict(
    sample_dt=0.05,            # 20 Hz: commands, measured prompt, prediction
    # the tube gates the robot (p2a.sim.gate): slow down where the tube's half-width exceeds
    # slow_fraction of the skill's size, hold where it exceeds max_fraction
    gate=dict(level=0.95, slow_fraction=0.15, max_fraction=0.3, min_speed=0.3),
    blend_samples=10,          # samples over which the held pose blends into the prediction
    hold_time=1.0,             # s to hold when there is nothing to execute
    ramp=0.3,                  # s to start from / come to rest
    truncate=None,             # execute at most this many predicted samples (tests)
    infeasible="prefix",       # a path the arm cannot execute: "prefix" (then hold) or "refuse"
    checkpoint=None,           # load the skill(s) from this checkpoint instead of fitting
)
#: Passive takeover defaults (the ``scenario`` config group overrides any of them).
PASSIVE = dict(
    name="passive", demo="treble_clef", demo_at=[-0.13, 0.0], draw_demo=True,
    intended=dict(scale=0.8, angle_deg=25.0, at=[0.13, 0.0]),
    operator=dict(gain=10.0, feedback=2.0, speed=1.0),
    channel=dict(latency=0.05, jitter=0.01, loss=0.05, seed=0, corrupt=0.0),
    cut_fraction=0.4,
    watchdog=dict(timeout=0.2, connect_timeout=1.0, adaptive=True, false_alarm=1e-5,
                  max_timeout=1.0, window=200, min_packets=3),
    command_ttl=0.1, done_time=0.25, **_COMMON,
)
#: Active takeover defaults.
ACTIVE = dict(
    name="active", library={"alpha": [-0.2, 0.02], "s": [-0.06, 0.0]}, skill="s",
    draw_demo=False, intended=dict(scale=1.2, angle_deg=-15.0, at=[0.15, 0.0]),
    release_fraction=0.45, hand=dict(stiffness=400.0, damping=20.0, max_force=20.0, speed=1.0),
    release=dict(hold_force=1.0, release_force=0.3, dwell=0.03), release_timeout=1.0,
    # told "keep drawing" (released before the library committed), the operator takes the pen
    # again after regrab_delay s and draws on for extra_fraction of the skill, at most retries
    # times; the arm stays compliant meanwhile
    keep_drawing=dict(retries=0, extra_fraction=0.1, regrab_delay=0.5),
    **_COMMON,
)
#: Spatial takeover defaults: a 3-D skill (a space curve of p2a.space_corpus) in the free
#: space above the board, learned from the arm guided along it; teleoperation of a moved,
#: turned, tilted and scaled copy is lost and GeoGP completes it in 3-D.
SPATIAL = dict(
    name="spatial", shape="viviani", size=0.12, demo_at=[-0.12, 0.0, 0.1],
    intended=dict(scale=0.8, angle_deg=30.0, tilt_deg=20.0, at=[0.12, 0.0, 0.1]),
    operator=dict(gain=10.0, feedback=2.0, speed=1.0),
    channel=dict(latency=0.05, jitter=0.01, loss=0.05, seed=0, corrupt=0.0),
    cut_fraction=0.4,
    watchdog=dict(timeout=0.2, connect_timeout=1.0, adaptive=True, false_alarm=1e-5,
                  max_timeout=1.0, window=200, min_packets=3),
    command_ttl=0.1, **{k: v for k, v in _COMMON.items() if k != "checkpoint"},
)
SCENARIOS = {"passive": PASSIVE, "active": ACTIVE, "spatial": SPATIAL}

_COMMON_RULES = dict(
    sample_dt=POSITIVE, blend_samples=integer(1), hold_time=NONNEG,
    gate=dict(level=number(0, 1, lo_open=True, hi_open=True), slow_fraction=POSITIVE,
              max_fraction=POSITIVE, min_speed=number(0, 1, lo_open=True)),
    ramp=NONNEG, truncate=optional(integer(1)), infeasible=choice("prefix", "refuse"),
    checkpoint=optional(text), draw_demo=boolean,
    intended=dict(scale=POSITIVE, angle_deg=FINITE, at=VEC2),
    name=choice(*SCENARIOS),
)
_LINK_RULES = dict(
    operator=dict(gain=POSITIVE, feedback=NONNEG, speed=POSITIVE),
    channel=dict(latency=NONNEG, jitter=NONNEG, loss=number(0, 1, hi_open=True),
                 seed=integer(0), corrupt=FRACTION),
    cut_fraction=optional(FRACTION),
    watchdog=dict(timeout=POSITIVE, connect_timeout=POSITIVE, adaptive=boolean,
                  false_alarm=number(0, 1, lo_open=True, hi_open=True),
                  max_timeout=POSITIVE, window=integer(2), min_packets=integer(2)),
    command_ttl=POSITIVE)


def _space_shape(v):
    from p2a.space_corpus import space_corpus_names

    names = space_corpus_names(kinds="space_curve")
    return None if v in names else f"is not a space curve of p2a.space_corpus ({', '.join(names)})"

_RULES = {
    "passive": dict(_COMMON_RULES, **_LINK_RULES, demo=_demo_name, demo_at=VEC2,
                    done_time=POSITIVE),
    "spatial": dict(
        {k: v for k, v in _COMMON_RULES.items() if k not in ("checkpoint", "draw_demo")},
        **_LINK_RULES, shape=_space_shape, size=POSITIVE, demo_at=vector(3),
        intended=dict(scale=POSITIVE, angle_deg=FINITE, tilt_deg=FINITE, at=vector(3))),
    "active": dict(
        _COMMON_RULES, library=None, skill=text, release_fraction=number(0, 1, lo_open=True),
        hand=dict(stiffness=NONNEG, damping=NONNEG, max_force=POSITIVE, speed=POSITIVE),
        release=dict(hold_force=POSITIVE, release_force=NONNEG, dwell=POSITIVE),
        release_timeout=POSITIVE,
        keep_drawing=dict(retries=integer(0), extra_fraction=number(0, 1, lo_open=True),
                          regrab_delay=NONNEG)),
}

_SIM_RULES = dict(
    gui=boolean, realtime=boolean, dt=number(0, 0.01, lo_open=True), threads=optional(integer(1)),
    board=dict(centre=vector(3), size=vector(2, POSITIVE), margin=NONNEG, touch_tolerance=POSITIVE),
    robot=dict(pen_offset=POSITIVE, joint_noise=NONNEG, seed=integer(0)),
    controller=dict(K=vector(6, NONNEG), D=vector(6, NONNEG), K_null=NONNEG, D_null=NONNEG,
                    script=boolean, backend=choice("torch", "numpy")),
    compliant=dict(K=vector(6, NONNEG), D=vector(6, NONNEG)),
    ink_spacing=POSITIVE, settle=NONNEG, travel=dict(lift=POSITIVE, speed=POSITIVE),
    safety=dict(saturation_ms=POSITIVE, stop_time=number(0.002, lo_open=False)),
    reach=dict(tolerance=POSITIVE, joint_margin=NONNEG, spacing=POSITIVE, min_singular=NONNEG),
)
_GOAL_RULES = dict(ink_error_mm=optional(POSITIVE), path_error_mm=optional(POSITIVE),
                   tracking_rms_mm=optional(POSITIVE),
                   takeover_latency_ms=optional(POSITIVE), ink_coverage=optional(number(0, 1)),
                   coverage_tolerance_mm=POSITIVE)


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


def resolve(defaults: dict, overrides, prefix: str) -> dict:
    """The defaults with ``overrides`` merged in (nested dicts merged key by key); unknown
    keys raise :class:`SettingError`. Values are not checked here (see :func:`check`)."""
    overrides = dict(overrides or {})
    out = {}
    for key, v in overrides.items():
        if key not in defaults:
            raise SettingError(f"{prefix}.{key}", v,
                               f"is not a setting (known: {', '.join(sorted(defaults))})")
    for key, d in defaults.items():
        v = overrides.get(key, d)
        if isinstance(d, dict) and isinstance(v, dict) and key != "library":
            unknown = sorted(set(v) - set(d))
            if unknown:
                raise SettingError(f"{prefix}.{key}.{unknown[0]}", v[unknown[0]],
                                   f"is not a setting (known: {', '.join(sorted(d))})")
            v = {**d, **v}
        out[key] = v
    return out


def resolve_scenario(name: str, overrides=None, prefix: str = "scenario") -> dict:
    """The full settings of scenario ``name`` with ``overrides``, every value checked."""
    if name not in SCENARIOS:
        raise SettingError(f"{prefix}.name", name, f"must be one of {', '.join(SCENARIOS)}")
    sc = resolve(SCENARIOS[name], overrides, prefix)
    check(sc, _RULES[name], prefix)
    g = sc["gate"]
    if g["slow_fraction"] > g["max_fraction"]:
        raise SettingError(f"{prefix}.gate.slow_fraction", g["slow_fraction"],
                           f"must not exceed gate.max_fraction={g['max_fraction']:g}")
    if name == "active":
        lib = sc["library"]
        if not isinstance(lib, dict) or not lib:
            raise SettingError(f"{prefix}.library", lib, "must map skill names to positions (u, v)")
        for skill, at in lib.items():
            if _demo_name(skill):
                raise SettingError(f"{prefix}.library", skill, _demo_name(skill))
            if VEC2(at):
                raise SettingError(f"{prefix}.library.{skill}", at, VEC2(at))
        if sc["skill"] not in lib:
            raise SettingError(f"{prefix}.skill", sc["skill"],
                               f"is not in the library ({', '.join(lib)})")
        if sc["release"]["release_force"] >= sc["release"]["hold_force"]:
            raise SettingError(f"{prefix}.release.release_force", sc["release"]["release_force"],
                               f"must be below release.hold_force={sc['release']['hold_force']:g}")
    return sc


def check_sim(values: dict, prefix: str = "sim") -> None:
    """Check world settings (a :class:`~p2a.sim.world.WorldConfig` as a dict)."""
    check(values, _SIM_RULES, prefix)
    b = values.get("board", {})
    if min(b["size"]) / 2 - b["margin"] <= 0:
        raise SettingError(f"{prefix}.board.margin", b["margin"],
                           f"leaves no drawable area on a board of size {_show(b['size'])}")


def check_goals(values: dict, prefix: str = "goals") -> None:
    check(values, _GOAL_RULES, prefix)
