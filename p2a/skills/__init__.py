"""A library of skills: recognise a prompt, complete it, say when it is none of them.

>>> from p2a.datasets.demos import load_demo
>>> from p2a.skills import SkillLibrary
>>> lib = SkillLibrary(); lib.add("s", load_demo("s")); lib.add("alpha", load_demo("alpha"))
>>> lib.classify(load_demo("alpha")[:60]).skill
'alpha'
"""
from __future__ import annotations

from p2a._lazy import lazy_exports

#: public name -> the module that defines it (imported on first use)
_EXPORTS = {
    'DollarOne': 'p2a.skills.dollar',
    'DollarP': 'p2a.skills.dollar',
    'DollarResult': 'p2a.skills.dollar',
    'SignatureIndex': 'p2a.skills.index',
    'signature': 'p2a.skills.index',
    'Classification': 'p2a.skills.library',
    'SkillLibrary': 'p2a.skills.library',
    'UnknownPrompt': 'p2a.skills.library',
    'OpenSetRule': 'p2a.skills.open_set',
    'RenditionRule': 'p2a.skills.open_set',
    'fit_open_set': 'p2a.skills.open_set',
    'load_open_set': 'p2a.skills.open_set',
    'threshold_ceiling': 'p2a.skills.open_set',
}
__all__ = sorted(_EXPORTS)

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
