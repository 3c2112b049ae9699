"""The takeover itself: settings and set-up, the reach check, the tube gate, the continuation,
outcome and report.

>>> from p2a.sim.takeover import Goals
>>> Goals().as_dict()["ink_coverage"]
0.95
"""
from __future__ import annotations

from p2a._lazy import lazy_exports

#: public name -> the module that defines it (imported on first use)
_EXPORTS = {
    'Continuation': 'p2a.sim.takeover.continuation',
    'plan_continuation': 'p2a.sim.takeover.continuation',
    'Plan': 'p2a.sim.takeover.continuation',
    'plan_takeover': 'p2a.sim.takeover.continuation',
    'execute': 'p2a.sim.takeover.continuation',
    'Gate': 'p2a.sim.takeover.gate',
    'GateDecision': 'p2a.sim.takeover.gate',
    'skill_size': 'p2a.sim.takeover.gate',
    'retime': 'p2a.sim.takeover.gate',
    'learnable': 'p2a.sim.takeover.learn',
    'learn_from_run': 'p2a.sim.takeover.learn',
    'Goals': 'p2a.sim.takeover.outcome',
    'Stop': 'p2a.sim.takeover.outcome',
    'Verdict': 'p2a.sim.takeover.outcome',
    'judge': 'p2a.sim.takeover.outcome',
    'ink_coverage': 'p2a.sim.takeover.outcome',
    'takeover_index': 'p2a.sim.takeover.outcome',
    'OUTCOMES': 'p2a.sim.takeover.outcome',
    'Reach': 'p2a.sim.takeover.reach',
    'check_path': 'p2a.sim.takeover.reach',
    'TakeoverResult': 'p2a.sim.takeover.report',
    'finish': 'p2a.sim.takeover.report',
    'reflex_stop': 'p2a.sim.takeover.report',
    'reach_metrics': 'p2a.sim.takeover.report',
    'gate_metrics': 'p2a.sim.takeover.report',
    'prediction_metrics': 'p2a.sim.takeover.report',
    'on_grid_ms': 'p2a.sim.takeover.report',
    'base_metrics': 'p2a.sim.takeover.report',
    'record_verdict': 'p2a.sim.takeover.report',
    'execute_plan': 'p2a.sim.takeover.report',
    'SettingError': 'p2a.sim.takeover.settings',
    'TakeoverSettings': 'p2a.sim.takeover.settings',
    'OnBoardSettings': 'p2a.sim.takeover.settings',
    'LinkedSettings': 'p2a.sim.takeover.settings',
    'resolve': 'p2a.sim.takeover.settings',
    'resolve_settings': 'p2a.sim.takeover.settings',
    'check_sim': 'p2a.sim.takeover.settings',
    'check_goals': 'p2a.sim.takeover.settings',
    'check': 'p2a.sim.takeover.settings',
    'setting': 'p2a.sim.takeover.settings',
    'nested': 'p2a.sim.takeover.settings',
    'rules_of': 'p2a.sim.takeover.settings',
    'number': 'p2a.sim.takeover.settings',
    'integer': 'p2a.sim.takeover.settings',
    'boolean': 'p2a.sim.takeover.settings',
    'choice': 'p2a.sim.takeover.settings',
    'vector': 'p2a.sim.takeover.settings',
    'optional': 'p2a.sim.takeover.settings',
    'text': 'p2a.sim.takeover.settings',
    'Setup': 'p2a.sim.takeover.setup',
    'world_settings': 'p2a.sim.takeover.setup',
    'goal_settings': 'p2a.sim.takeover.setup',
    'build_model': 'p2a.sim.takeover.setup',
    'similarity': 'p2a.sim.takeover.setup',
}
__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
