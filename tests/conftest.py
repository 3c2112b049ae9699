import os

import numpy as np
import pytest

os.environ.setdefault("MPLBACKEND", "Agg")

from p2a.datasets.demos import load_demo  # noqa: E402
from p2a.geometry.similarity import Similarity  # noqa: E402


@pytest.fixture(scope="session")
def demos():
    return {n: load_demo(n) for n in ("treble_clef", "alpha", "s", "spiral", "figure_eight", "heart")}


@pytest.fixture
def moved():
    """A fixed similarity: scale 1.7, 0.9 rad, shifted."""
    return Similarity(1.7, 0.9, np.array([0.3, -0.2]))


# ------------------------------------------------------------------ skips
# Every skip is counted and listed at the end of a run. Under CI (CI=true) a skip fails the
# run: whatever a test needs is installed there, so a skip means something broke.
_SKIPPED: list[tuple[str, str]] = []


def _in_ci() -> bool:
    return os.environ.get("CI", "").strip().lower() in ("1", "true", "yes")


def _note_skip(report):
    if report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        _SKIPPED.append((report.nodeid, reason))


def pytest_runtest_logreport(report):
    _note_skip(report)


def pytest_collectreport(report):
    _note_skip(report)


def pytest_sessionfinish(session, exitstatus):
    if _in_ci() and _SKIPPED and exitstatus == 0:
        session.exitstatus = 1


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    terminalreporter.write_line(f"skipped tests: {len(_SKIPPED)}")
    for nodeid, reason in _SKIPPED:
        terminalreporter.write_line(f"  {nodeid}: {reason}")
    if _in_ci() and _SKIPPED:
        terminalreporter.write_line("CI=true: no test may skip here, so this run fails", red=True)
