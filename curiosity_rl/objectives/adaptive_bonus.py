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

That signal stays near 0 when μ ≈ π (measured on Hopper-v5: α never left ~0, BENCHMARKS.md
section 5). The second signal, :meth:`AdaptiveBonusWeight.update_returns`, is EIPO's own: the
extrinsic returns of the two policies' episodes, measured on the data (``dual.target_share``
lets π collect on some env copies). Each policy's return is an exponential moving average over
its finished episodes, and the gap is relative and scaled by a tolerance,

    gap = clip((R̄_μ - R̄_π) / (tolerance · max(|R̄_π|, 1)), -1, 1),

so a μ that trails π by ``tolerance`` (5% by default, issue 16's dense goal) moves α by the full
``lr`` per iteration, and one level with π or ahead lets α decay to 0.

The step's scale. With ``scale="linear"`` (the first form) α itself moves by ``lr · gap``, so
the number of iterations the constraint needs to bring β_eff from β to a level β* grows with
β/β* (from β 5 to 0.1, α must reach 49: ~980 full steps at lr 0.05, a whole 1M-frame run).
With ``scale="log"`` the step is taken on η = log(1 + α), so β_eff = β · exp(-η) changes by
the same factor exp(∓lr·|gap|) per iteration whatever β is, and any starting β reaches the
level the constraint holds in a number of iterations that grows only with log(β/β*) (~78 from
5 to 0.1 at lr 0.05): the multiplier's update in log space, as SAC's temperature is learnt
through log α (Haarnoja et al., "Soft Actor-Critic Algorithms and Applications", 2018, sec. 5).
"""
from __future__ import annotations

import math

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
        scale: ``"linear"`` (α steps by ``lr · gap``) or ``"log"`` (log(1 + α) steps by
            ``lr · gap``: β_eff moves by a factor per iteration, whatever β is).

    Examples:
        >>> import torch
        >>> weight = AdaptiveBonusWeight(beta=0.1, lr=0.5)
        >>> round(weight.update(torch.full((100,), -1.0) + 0.1 * torch.randn(100)), 4)  # μ worse than π
        0.0667
    """

    def __init__(self, beta: float, lr: float = 0.05, alpha_max: float = 100.0, *,
                 return_ema: float = 0.1, tolerance: float = 0.05, scale: str = "linear"):
        super().__init__()
        if scale not in ("linear", "log"):
            raise ValueError(f"scale must be 'linear' or 'log', got {scale!r}")
        if not alpha_max > 0:
            raise ValueError(f"alpha_max must be > 0, got {alpha_max}")
        self.scale = scale
        if not beta >= 0:
            raise ValueError(f"beta must be >= 0, got {beta}")
        if not lr > 0:
            raise ValueError(f"lr must be > 0, got {lr}")
        self.beta = float(beta)
        self.lr = float(lr)
        self.alpha_max = float(alpha_max)
        if not 0 < return_ema <= 1:
            raise ValueError(f"return_ema must be in (0, 1], got {return_ema}")
        if not tolerance > 0:
            raise ValueError(f"tolerance must be > 0, got {tolerance}")
        self.return_ema, self.tolerance = float(return_ema), float(tolerance)
        self.register_buffer("alpha", torch.zeros((), dtype=torch.float64))
        # bias-corrected EMA of the extrinsic episode returns of μ and π (Adam's correction: the
        # weighted sum over the sum of the weights, so the first episodes count equally)
        self.register_buffer("return_sums", torch.zeros(2, dtype=torch.float64))
        self.register_buffer("return_weights", torch.zeros(2, dtype=torch.float64))
        self.last_gap = float("nan")

    @property
    def value(self) -> float:
        """β_eff, the weight to apply to the next batch's intrinsic reward."""
        return self.beta / (1.0 + float(self.alpha))

    @property
    def returns(self) -> torch.Tensor:
        """The moving averages (R̄_μ, R̄_π) of the extrinsic episode returns (NaN before any)."""
        return torch.where(self.return_weights > 0, self.return_sums / self.return_weights.clamp_min(1e-300),
                           torch.full_like(self.return_sums, float("nan")))

    @staticmethod
    def gap(extrinsic_advantage: torch.Tensor) -> float:
        """The normalised constraint gap mean[Â_E] / std[Â_E], clipped to [-1, 1]."""
        adv = extrinsic_advantage.detach().reshape(-1).double()
        if adv.numel() < 2:
            return 0.0
        return float((adv.mean() / adv.std().clamp_min(1e-8)).clamp(-1.0, 1.0))

    def _load_from_state_dict(self, state_dict, prefix, *args, **kwargs):
        for name in ("return_sums", "return_weights"):  # checkpoints from before update_returns
            state_dict.setdefault(prefix + name, getattr(self, name).clone())
        super()._load_from_state_dict(state_dict, prefix, *args, **kwargs)

    def _step(self, gap: float) -> float:
        self.last_gap = gap
        if self.scale == "log":  # η = log(1 + α) steps, so β_eff = β·exp(-η) moves by a factor
            eta = math.log1p(float(self.alpha)) - self.lr * gap
            alpha = math.expm1(min(max(eta, 0.0), math.log1p(self.alpha_max)))
        else:
            alpha = min(max(float(self.alpha) - self.lr * gap, 0.0), self.alpha_max)
        self.alpha.fill_(alpha)
        return self.value

    @torch.no_grad()
    def update(self, extrinsic_advantage: torch.Tensor) -> float:
        """One step of α on the batch's extrinsic advantages of μ's actions; returns β_eff."""
        return self._step(self.gap(extrinsic_advantage))

    @torch.no_grad()
    def update_returns(self, behavior_returns: torch.Tensor, target_returns: torch.Tensor) -> float:
        """One step of α on the extrinsic returns of the episodes each policy ended in this batch.

        Each finished episode moves its policy's moving average by ``return_ema``; α steps
        every iteration on the gap between the current averages (on a batch where no episode
        ended, the standing gap), and by 0 until both policies have finished an episode.
        Returns β_eff.
        """
        tau = self.return_ema
        for i, returns in enumerate((behavior_returns, target_returns)):
            for r in returns.detach().reshape(-1).double().tolist():
                self.return_sums[i] = (1 - tau) * self.return_sums[i] + tau * r
                self.return_weights[i] = (1 - tau) * self.return_weights[i] + tau
        if not bool((self.return_weights > 0).all()):
            return self._step(0.0)
        mu, pi = self.returns.tolist()
        gap = (mu - pi) / (self.tolerance * max(abs(pi), 1.0))
        return self._step(min(max(gap, -1.0), 1.0))
