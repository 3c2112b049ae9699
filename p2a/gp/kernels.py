"""Kernels by name and the batched exact GP that GPyTorch trains.
"""

from __future__ import annotations

import copy

import gpytorch
import torch

from p2a.config import plain

KERNELS = {
    "rbf": (gpytorch.kernels.RBFKernel, {}),
    "matern52": (gpytorch.kernels.MaternKernel, {"nu": 2.5}),
    "matern32": (gpytorch.kernels.MaternKernel, {"nu": 1.5}),
    "matern12": (gpytorch.kernels.MaternKernel, {"nu": 0.5}),
}
def make_kernel(spec, ard_num_dims: int, batch_shape: torch.Size) -> gpytorch.kernels.Kernel:
    """Base kernel (no output scale) from ``"rbf"``, ``"matern52"``, ``{"name": ...}`` or a
    Hydra ``{"_target_": "gpytorch.kernels.SomeKernel", ...}`` node. ARD over the inputs
    unless the node says otherwise.

    >>> make_kernel("matern52", 3, torch.Size([2])).nu
    2.5
    >>> make_kernel({"_target_": "gpytorch.kernels.RBFKernel"}, 3, torch.Size([])).ard_num_dims
    3"""
    spec = plain(spec)
    if isinstance(spec, gpytorch.kernels.Kernel):
        return copy.deepcopy(spec)
    if isinstance(spec, str):
        spec = {"name": spec}
    if not isinstance(spec, dict):
        raise ValueError(f"kernel must be a name, a dict or a gpytorch Kernel, got {spec!r}")
    if "_target_" in spec:
        import hydra.utils
        node = dict(spec)
        node.setdefault("ard_num_dims", ard_num_dims)
        node.setdefault("batch_shape", batch_shape)
        try:
            kernel = hydra.utils.instantiate(node)
        except Exception as exc:
            raise ValueError(f"cannot build kernel {spec['_target_']!r}: {exc}") from None
        if not isinstance(kernel, gpytorch.kernels.Kernel):
            raise ValueError(f"{spec['_target_']!r} is not a gpytorch Kernel")
        return kernel
    name = spec.get("name")
    if name not in KERNELS:
        raise ValueError(f"unknown kernel {name!r}; known: {sorted(KERNELS)} or a _target_ node")
    cls, kw = KERNELS[name]
    return cls(ard_num_dims=ard_num_dims, batch_shape=batch_shape, **kw)
class _IndependentExactGP(gpytorch.models.ExactGP):
    """One batched ExactGP: batch dimension = output index (m independent GPs)."""

    def __init__(self, x, y, likelihood, kernel, m):
        super().__init__(x, y, likelihood)
        self.mean_module = gpytorch.means.ZeroMean(batch_shape=torch.Size([m]))
        self.covar_module = gpytorch.kernels.ScaleKernel(kernel, batch_shape=torch.Size([m]))

    def forward(self, x):
        return gpytorch.distributions.MultivariateNormal(self.mean_module(x), self.covar_module(x))
