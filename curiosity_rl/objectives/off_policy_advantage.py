"""GAE with importance-truncated traces: advantages and value targets of one policy on another
policy's data.

Dual TRPO's target policy π learns from the behaviour policy μ's trajectories. Plain GAE on
those trajectories (the report's choice) estimates μ's advantages, not π's. Here the
traces are cut per step by c_t = λ·min(c̄, ρ_t), ρ_t = π(a_t|s_t) / μ(a_t|s_t), as in
Retrace (Munos et al. 2016), V-trace (Espeholt et al. 2018, eq. 1) and GePPO's
off-policy-corrected GAE (Queeney et al. 2021, sec. 5):

    δ_t   = r_t + γ (1 - terminated_t) V(s_{t+1}) - V(s_t)
    Â_t   = δ_t + γ (1 - done_t) c_{t+1} Â_{t+1}             (policy advantage)
    y_t   = V(s_t) + min(ρ̄, ρ_t) Â_t                          (critic target)

The first action's correction is left to the importance-weighted surrogate
mean[π/μ · Â] (eq. 6.2); later actions are corrected by the cut traces, so an action that π
would rarely take stops the credit flowing back through it. With λ = 1 and c̄ = ρ̄ = 1, y_t is
V-trace's target v_t; with ρ ≡ 1 (π = μ) both reduce exactly to GAE and its value target.
"""
from __future__ import annotations

import torch

__all__ = ["truncated_trace_gae"]


@torch.no_grad()
def truncated_trace_gae(
    gamma: float,
    lmbda: float,
    value: torch.Tensor,
    next_value: torch.Tensor,
    reward: torch.Tensor,
    done: torch.Tensor,
    terminated: torch.Tensor,
    log_ratio: torch.Tensor,
    *,
    trace_clip: float = 1.0,
    target_clip: float = 1.0,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Advantages Â and critic targets y of the policy whose log-ratio to the collecting
    policy is ``log_ratio`` (see the module docstring for the recursion).

    All tensors have shape ``[..., T, 1]`` with time at dim -2, as TorchRL's functional
    estimators take them; ``done`` ends an episode (terminated or truncated) and stops the
    trace, ``terminated`` also stops the bootstrap.

    Args:
        gamma, lmbda: discount γ and GAE's λ.
        value, next_value: V(s_t), V(s_{t+1}) of the learning policy's critic.
        reward: r_t.
        done, terminated: booleans.
        log_ratio: log π(a_t|s_t) - log μ(a_t|s_t).
        trace_clip: c̄ of the traces c_t = λ·min(c̄, ρ_t).
        target_clip: ρ̄ of the critic target's first-step weight.

    Returns:
        ``(advantage, value_target)``, each shaped like ``value``.

    Examples:
        >>> import torch
        >>> from torchrl.objectives.value.functional import generalized_advantage_estimate
        >>> T = 5
        >>> v, nv, r = torch.randn(T, 1), torch.randn(T, 1), torch.randn(T, 1)
        >>> d = torch.zeros(T, 1, dtype=torch.bool)
        >>> adv, target = truncated_trace_gae(0.99, 0.95, v, nv, r, d, d, torch.zeros(T, 1))
        >>> gae, gae_target = generalized_advantage_estimate(0.99, 0.95, v, nv, r, d, d)
        >>> bool(torch.allclose(adv, gae, atol=1e-6) and torch.allclose(target, gae_target, atol=1e-6))
        True
    """
    ratio = log_ratio.exp()
    not_terminated = (~terminated).to(value.dtype)
    not_done = (~done).to(value.dtype)
    delta = reward + gamma * not_terminated * next_value - value
    traces = lmbda * ratio.clamp(max=trace_clip)
    advantage = torch.empty_like(delta)
    running = torch.zeros_like(delta[..., -1, :])
    for t in range(delta.shape[-2] - 1, -1, -1):
        running = delta[..., t, :] + gamma * not_done[..., t, :] * running
        advantage[..., t, :] = running
        # the trace into step t - 1 carries c_t, the cut of π/μ at the action of step t
        running = traces[..., t, :] * running
    value_target = value + ratio.clamp(max=target_clip) * advantage
    return advantage, value_target
