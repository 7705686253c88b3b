"""An exponential moving average of a policy's parameters, to evaluate beside the policy.

Nikishin et al. 2018, "Improving Stability in Deep Reinforcement Learning with Weight
Averaging" (UAI workshop): the average of a policy's recent iterates is more stable than the
last iterate, whose return a single update can break. Here the average is an EMA,
θ̄ ← τ·θ̄ + (1 - τ)·θ after every update, starting from θ̄ = θ at construction.

Training never reads the average: it is a second copy of the actor that an evaluation can act
with (``eval.average_decay``; ``eval_return_avg`` in metrics.csv beside ``eval_return``).
"""
from __future__ import annotations

import copy

import torch
from torch import nn

__all__ = ["PolicyAverage"]


class PolicyAverage(nn.Module):
    """θ̄ ← τ·θ̄ + (1 - τ)·θ for every parameter of ``actor`` (buffers are copied, not averaged).

    Args:
        actor: the policy to average (any ``nn.Module``; a TorchRL actor keeps its keys and
            its distribution, so ``average.actor`` acts exactly like ``actor`` would).
        decay: τ in [0, 1). 0 copies the policy at every update; 0.9 averages about the last
            ten updates.

    ``state_dict`` holds the averaged actor's parameters (``actor.*``), so a checkpoint
    resumes the average where it stopped.

    Examples:
        >>> net = nn.Linear(2, 1)
        >>> avg = PolicyAverage(net, decay=0.5)
        >>> with torch.no_grad():
        ...     _ = net.weight.add_(2.0)
        >>> avg.update(net)
        >>> bool(torch.allclose(avg.actor.weight, net.weight - 1.0))
        True
    """

    def __init__(self, actor: nn.Module, decay: float):
        super().__init__()
        if not 0 <= decay < 1:
            raise ValueError(f"decay must be in [0, 1), got {decay}")
        self.decay = float(decay)
        self.actor = copy.deepcopy(actor)
        for p in self.actor.parameters():
            p.requires_grad_(False)

    @torch.no_grad()
    def update(self, actor: nn.Module) -> None:
        """Move the average towards ``actor``'s current parameters (same architecture)."""
        for p_avg, p in zip(self.actor.parameters(), actor.parameters(), strict=True):
            p_avg.mul_(self.decay).add_(p.detach(), alpha=1.0 - self.decay)
        for b_avg, b in zip(self.actor.buffers(), actor.buffers(), strict=True):
            b_avg.copy_(b)
