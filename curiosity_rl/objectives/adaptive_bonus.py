"""The bonus weight as a constraint, not a constant (Dual TRPO, issue 16 mechanism 4).

EIPO (Chen et al., "Redeeming Intrinsic Rewards via Constrained Optimization", NeurIPS 2022,
sec. 3) trains the bonus-driven policy under the constraint that its extrinsic return is no
lower than that of the extrinsic-only policy, with a Lagrange multiplier α updated by clipped
gradient steps on the constraint's gap. Here the bonus weight is β_eff = β / (1 + α) with
α ≥ 0, and the gap comes from the batch itself: by the performance-difference lemma,

    J_E(μ) - J_E(π) = 1/(1-γ) · E_{s~d_μ, a~μ}[A_E^π(s, a)],

so the mean of the target's *unnormalised* extrinsic advantages over the behaviour's own
steps estimates the sign of the gap. It is negative when the bonus leads μ to actions that π
(the extrinsic-only policy) values less: then α grows and β_eff shrinks; when μ does at
least as well, α decays back to 0 and the full β returns. The advantages should estimate
A^π, i.e. come from the truncated-trace GAE of the target (``target_value_estimator:
traced_gae``), whose critic regresses on π's values; with plain GAE the target critic tracks
μ's return and the signal is biased towards 0.
"""
from __future__ import annotations

import torch
from torch import nn

__all__ = ["AdaptiveBonusWeight"]


class AdaptiveBonusWeight(nn.Module):
    """β_eff = β / (1 + α), α updated by ``update(extrinsic_advantage)``.

    Args:
        beta: the nominal weight β (the config's ``novelty.beta``).
        lr: step size of α per iteration (EIPO's ``alpha_lr`` is 0.01 with its gradient
            clipped to 1; one iteration here moves α by at most ``lr``).
        alpha_max: upper bound of α (β_eff >= β / (1 + alpha_max)).

    Examples:
        >>> import torch
        >>> weight = AdaptiveBonusWeight(beta=0.1, lr=0.5)
        >>> round(weight.update(torch.full((100,), -1.0) + 0.1 * torch.randn(100)), 4)  # μ worse than π
        0.0667
    """

    def __init__(self, beta: float, lr: float = 0.05, alpha_max: float = 100.0):
        super().__init__()
        if not beta >= 0:
            raise ValueError(f"beta must be >= 0, got {beta}")
        if not lr > 0:
            raise ValueError(f"lr must be > 0, got {lr}")
        self.beta = float(beta)
        self.lr = float(lr)
        self.alpha_max = float(alpha_max)
        self.register_buffer("alpha", torch.zeros((), dtype=torch.float64))

    @property
    def value(self) -> float:
        """β_eff, the weight to apply to the next batch's intrinsic reward."""
        return self.beta / (1.0 + float(self.alpha))

    @staticmethod
    def gap(extrinsic_advantage: torch.Tensor) -> float:
        """The normalised constraint gap mean[Â_E] / std[Â_E], clipped to [-1, 1]."""
        adv = extrinsic_advantage.detach().reshape(-1).double()
        if adv.numel() < 2:
            return 0.0
        return float((adv.mean() / adv.std().clamp_min(1e-8)).clamp(-1.0, 1.0))

    @torch.no_grad()
    def update(self, extrinsic_advantage: torch.Tensor) -> float:
        """One step of α on the batch's extrinsic advantages of μ's actions; returns β_eff."""
        alpha = float(self.alpha) - self.lr * self.gap(extrinsic_advantage)
        self.alpha.fill_(min(max(alpha, 0.0), self.alpha_max))
        return self.value
