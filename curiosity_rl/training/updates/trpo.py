"""TRPO (report Algorithm 1): advantages, one trust-region step, critic epochs."""
from __future__ import annotations

import torch
from tensordict import TensorDictBase

from curiosity_rl.objectives import TRPOLoss
from curiosity_rl.training.updates.base import (
    Agent,
    batch_explained_variance,
    critic_value_loss,
    fit_critic,
    policy_std,
    step_columns,
)

__all__ = ["TRPOAgent"]


class TRPOAgent(Agent):
    """On-policy TRPO on the env's reward: ``loss`` is a :class:`TRPOLoss` whose actor is
    both the collecting and the evaluated policy; ``critic_optimizer`` fits its critic with
    ``critic_epochs`` passes of ``critic_minibatch_size``-sample minibatches."""

    algorithm = "trpo"

    def __init__(self, loss: TRPOLoss, critic_optimizer: torch.optim.Optimizer, *, critic_epochs: int,
                 critic_minibatch_size: int):
        super().__init__(loss.actor_network, loss.actor_network, loss, {"critic": critic_optimizer})
        self.critic_epochs, self.critic_minibatch_size = critic_epochs, critic_minibatch_size

    def update(self, batch: TensorDictBase, iteration: int) -> dict:
        loss, keys, nonfinite = self.loss, self.loss.tensor_keys, self.nonfinite
        batch, row = nonfinite.screen(batch, iteration)  # NaN / inf transitions (train.nonfinite)
        with torch.no_grad():
            loss.value_estimator(nonfinite.cut(batch))  # Alg. 1 lines 5-6: Â and R̂ by GAE
        batch = nonfinite.keep(batch)
        explained = batch_explained_variance(batch, keys.value, keys.value_target)
        info = loss.trust_region_step(batch)  # lines 7-9: natural gradient, line search
        fit_critic(loss.loss_critic, self.optimizers["critic"], batch,  # line 10
                   [*loss.critic_network.in_keys, keys.value_target], self.critic_epochs, self.critic_minibatch_size)
        return {
            **row,
            **step_columns(info),
            "value_loss": critic_value_loss(loss.loss_critic, batch),
            "explained_variance": explained,
            "entropy": float(info["entropy"]),
            "policy_std": policy_std(self.policy),
        }
