"""Dual TRPO's value estimation: both policies' advantages and critic targets on μ's batch.

The behaviour μ's estimator is its TRPOLoss's (GAE on μ's reward: Algorithm 4 lines 9-10).
The target π's (lines 13-14) is, by ``DualTRPOLoss.target_value_estimator``:

* ``"gae"``: its TRPOLoss's GAE on the extrinsic reward (the report);
* ``"vtrace"``: GAE advantages, and V-trace critic targets (Espeholt et al. 2018, eq. 1);
* ``"traced_gae"``: advantages *and* critic targets from GAE with traces cut by min(1, π/μ)
  (:func:`~curiosity_rl.objectives.off_policy_advantage.truncated_trace_gae`; GePPO,
  Queeney et al. 2021).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import torch
from tensordict import TensorDictBase
from torch import nn
from torchrl.objectives.value.functional import vtrace_advantage_estimate

from curiosity_rl.objectives.off_policy_advantage import truncated_trace_gae

if TYPE_CHECKING:
    from curiosity_rl.objectives.dual_trpo_loss import DualTRPOLoss

__all__ = ["DualValueEstimator"]


class DualValueEstimator(nn.Module):
    """``estimator(batch)`` writes μ's advantage and value target and π's, in place.

    Built by :meth:`DualTRPOLoss.make_value_estimator`, with its ``gamma`` and ``lmbda``.
    """

    def __init__(self, loss: "DualTRPOLoss", gamma: float, lmbda: float):
        super().__init__()
        self.behavior = loss.behavior_loss.value_estimator
        self.target = loss.target_loss.value_estimator
        self.gamma = gamma
        self.lmbda = lmbda
        self._loss = [loss]  # a list, so the loss is not registered as a submodule (cycle)

    @torch.no_grad()
    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        self._loss[0]._require(tensordict, "value_estimator")
        self.behavior(tensordict)
        self.target(tensordict)
        mode = self._loss[0].target_value_estimator
        if mode == "vtrace":
            self._write_vtrace_targets(tensordict)
        elif mode == "traced_gae":
            self._write_traced_gae(tensordict)
        return tensordict

    def _target_values(self, tensordict: TensorDictBase) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """log π_θ̃(a|s) - log μ(a|s) of the stored actions, V'(s) and V'(s')."""
        loss = self._loss[0]
        keys = loss.tensor_keys
        log_pi = loss.target_loss._log_prob(loss.target_loss.get_dist(tensordict), tensordict)
        log_ratio = (log_pi - tensordict.get(keys.sample_log_prob)).unsqueeze(-1)
        critic = loss.target_critic
        value = critic(tensordict.select(*critic.in_keys, strict=False)).get(keys.target_value)
        next_td = tensordict.get("next")
        next_value = critic(next_td.select(*critic.in_keys, strict=False)).get(keys.target_value)
        return log_ratio, value, next_value

    def _write_vtrace_targets(self, tensordict: TensorDictBase) -> None:
        """V-trace targets v_s for the target critic (Espeholt et al. 2018, eq. 1).

        TorchRL's functional ``vtrace_advantage_estimate`` is given log π_θ̃ of the
        *stored* actions (the ``VTrace`` module of torchrl 0.15 evaluates log π on a
        fresh sample of π instead, so we compute the log-probabilities here).
        """
        loss = self._loss[0]
        keys = loss.tensor_keys
        log_ratio, value, next_value = self._target_values(tensordict)
        _, value_target = vtrace_advantage_estimate(
            self.gamma,
            log_ratio,
            torch.zeros_like(log_ratio),
            value,
            next_value,
            tensordict.get(("next", keys.reward)),
            tensordict.get(("next", keys.done)),
            tensordict.get(("next", keys.terminated)),
            rho_thresh=loss.vtrace_rho_thresh,
            c_thresh=loss.vtrace_c_thresh,
            time_dim=tensordict.ndim - 1,
        )
        tensordict.set(keys.target_value_target, value_target)

    def _write_traced_gae(self, tensordict: TensorDictBase) -> None:
        """The target's advantages and critic targets by truncated-trace GAE (GePPO)."""
        keys = self._loss[0].tensor_keys
        log_ratio, value, next_value = self._target_values(tensordict)
        advantage, value_target = truncated_trace_gae(
            self.gamma, self.lmbda, value, next_value,
            tensordict.get(("next", keys.reward)),
            tensordict.get(("next", keys.done)),
            tensordict.get(("next", keys.terminated)),
            log_ratio,
        )
        tensordict.set(keys.target_advantage, advantage)
        tensordict.set(keys.target_value_target, value_target)
