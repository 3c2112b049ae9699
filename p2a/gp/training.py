"""How the GPs are trained: :class:`TrainSettings`, thread count, denormals.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

import torch

from p2a.config import plain
from p2a.validation import positive, positive_int


@dataclass
class TrainSettings:
    """Hyperparameter training by exact marginal log likelihood (type-II maximum a posteriori).

    The defaults are what ``GeoGP()`` uses. A one-shot fit sees a single demonstration, so
    left to itself the likelihood interpolates it (noise at its floor, lengthscales drifting
    off); ``lengthscale_prior`` puts a log-normal prior on every lengthscale, centred on
    that many times the median nearest-neighbour distance between training inputs (the
    spacing the data actually has) with log-std ``prior_sigma``; None leaves it unregularised.
    The hyperparameters are learned on at most ``subset`` training points in a few evenly
    spread runs (the GP is then conditioned on all of them), which keeps the fit fast for
    long demonstrations.

    >>> TrainSettings().lengthscale_prior is not None
    True
    """

    optimizer: str = "lbfgs"     # "adam" | "lbfgs"
    iterations: int = 10
    lr: float = 1.0
    noise_floor: float = 1e-3    # lower bound on σn² (standardised targets): robustness off the demo
    subset: int | None = 400     # most training points used to learn the hyperparameters
    lengthscale_prior: float | None = 6.0   # prior median ℓ / median nearest-neighbour distance
    prior_sigma: float = 0.25    # log-std of the lengthscale prior

    def __post_init__(self):
        if self.optimizer not in ("adam", "lbfgs"):
            raise ValueError(f"optimizer must be 'adam' or 'lbfgs', got {self.optimizer!r}")
        self.iterations = positive_int(self.iterations, "train iterations")
        self.lr = positive(self.lr, "train lr")
        self.noise_floor = positive(self.noise_floor, "noise_floor")
        if self.subset is not None:
            self.subset = positive_int(self.subset, "train subset", minimum=2)
        if self.lengthscale_prior is not None:
            self.lengthscale_prior = positive(self.lengthscale_prior, "lengthscale_prior")
        self.prior_sigma = positive(self.prior_sigma, "prior_sigma")

    @classmethod
    def parse(cls, spec) -> TrainSettings | None:
        spec = plain(spec)
        if spec in (None, False):
            return None
        if spec is True:
            return cls()
        if isinstance(spec, dict):
            spec = dict(spec)
            if not spec.pop("enabled", True):
                return None
            try:
                return cls(**spec)
            except TypeError as exc:
                raise ValueError(f"bad train settings: {exc}") from None
        raise ValueError(f"train must be a bool or a dict, got {spec!r}")
# Below this many training points the likelihood's tensors are so small that torch's
# intra-op threads cost more than they give: a 190-point fit takes 88 ms on one thread and
# 170 ms on two (2-core CPU); at 400 points two threads are 20 % faster. That is for
# GPyTorch's MLL; the closed-form path (p2a.gp.mll) trains on one thread whatever the size: a
# 1000-sample fit (400 training windows) took 0.64 s on one and 1.2–1.35 s on two (2-core
# Xeon, median of 5).
SINGLE_THREAD_BELOW = 300
@contextlib.contextmanager
def _torch_threads(n: int):
    """Run the block with ``n`` torch intra-op threads, then restore the previous count."""
    before = torch.get_num_threads()
    if n != before:
        torch.set_num_threads(n)
    try:
        yield
    finally:
        if n != before:
            torch.set_num_threads(before)
@contextlib.contextmanager
def flush_denormals():
    """Run the block with subnormal floats read and written as zero on this thread, then
    restore the default (torch.set_flush_denormal sets the CPU's FTZ/DAZ bits, so NumPy and
    SciPy code on this thread obeys them too). A demonstration's far-apart windows give
    kernel entries and Cholesky factors below 1e-308, where float arithmetic is up to 20×
    slower: a 1000-sample fit took 2.3 s instead of 0.55 s (2-core Xeon), with the same
    hyperparameters. Values that small change no sum of these matrices. A caller who had
    turned flushing on keeps it on."""
    was_on = float(torch.tensor(1e-310, dtype=torch.float64) * 1.0) == 0.0   # no getter
    supported = torch.set_flush_denormal(True)
    try:
        yield
    finally:
        if supported and not was_on:
            torch.set_flush_denormal(False)
