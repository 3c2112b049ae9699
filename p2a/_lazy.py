"""Public names of a package imported on first use (PEP 562), so that importing the package
costs nothing until a name is used (``p2a`` and ``p2a.sim`` use it)."""

from __future__ import annotations

import importlib


def lazy_exports(package: str, exports: dict[str, str]):
    """``__getattr__`` and ``__dir__`` for ``package``: ``exports`` maps each public name to
    the module (absolute, or relative to ``package``) that defines it.

    >>> getattr_, dir_ = lazy_exports("p2a", {"Similarity": "p2a.geometry"})
    >>> getattr_("Similarity").__name__, "Similarity" in dir_()
    ('Similarity', True)
    """
    namespace = importlib.import_module(package).__dict__

    def __getattr__(name: str):
        if name not in exports:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(exports[name], package), name)
        namespace[name] = value          # the next access is a plain lookup
        return value

    def __dir__():
        return sorted(set(namespace) | set(exports))

    return __getattr__, __dir__
