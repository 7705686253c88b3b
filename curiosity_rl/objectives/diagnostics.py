"""Small diagnostics shared by the losses and the training loop's metrics."""
from __future__ import annotations

import torch

__all__ = ["explained_variance"]


def explained_variance(value: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """1 - Var[target - value] / Var[target]: how much of the value targets' variance the
    critic's predictions explain (1 is perfect, 0 is no better than a constant, negative
    is worse). The denominator is clamped at 1e-8 for constant targets.

    Examples:
        >>> t = torch.tensor([1.0, 2.0, 3.0, 4.0])
        >>> float(explained_variance(t, t)), float(explained_variance(torch.zeros(4) + t.mean(), t))
        (1.0, 0.0)
    """
    return 1 - (target - value).var() / target.var().clamp_min(1e-8)
