"""Diagnostics shared by the losses and the training loop."""
from __future__ import annotations

import torch

__all__ = ["explained_variance"]


def explained_variance(value: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """1 - Var[R̂ - V] / Var[R̂]: 1 for a perfect critic, 0 for a constant one, negative
    when the critic is worse than its mean (the quantity SB3 and ClipPPOLoss log).

    Examples:
        >>> import torch
        >>> float(explained_variance(torch.tensor([1.0, 2.0, 3.0]), torch.tensor([1.0, 2.0, 3.0])))
        1.0
    """
    return 1 - (target - value).var() / target.var().clamp_min(1e-8)
