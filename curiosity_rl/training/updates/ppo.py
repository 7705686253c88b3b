"""PPO (report Algorithm 2), the first-order baseline, with TorchRL's ``ClipPPOLoss``."""
from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.objectives import ClipPPOLoss

from curiosity_rl.training.updates.base import Agent, batch_explained_variance, critic_value_loss, policy_std

__all__ = ["PPOAgent"]


class PPOAgent(Agent):
    """``epochs`` passes of shuffled ``minibatch_size``-sample minibatches of the clipped
    surrogate + critic (+ entropy) loss, one Adam ``optimizer`` over actor and critic,
    gradients clipped to ``max_grad_norm``."""

    algorithm = "ppo"

    def __init__(self, loss: ClipPPOLoss, optimizer: torch.optim.Optimizer, *, epochs: int, minibatch_size: int,
                 max_grad_norm: float):
        super().__init__(loss.actor_network, loss.actor_network, loss, {"ppo": optimizer})
        self.epochs, self.minibatch_size, self.max_grad_norm = epochs, minibatch_size, max_grad_norm

    def _critic_loss(self, batch: TensorDictBase) -> torch.Tensor:
        return self.loss.loss_critic(batch)[0].mean()  # ClipPPOLoss returns it unreduced

    def update(self, batch: TensorDictBase, iteration: int) -> dict:
        loss, keys, optimizer = self.loss, self.loss.tensor_keys, self.optimizers["ppo"]
        params = [p for g in optimizer.param_groups for p in g["params"]]
        batch, screened = self.nonfinite.screen(batch, iteration)  # NaN / inf transitions (train.nonfinite)
        with torch.no_grad():
            loss.value_estimator(self.nonfinite.cut(batch))  # Alg. 2 line 5: Â and R̂ by GAE
        batch = self.nonfinite.keep(batch)
        explained = batch_explained_variance(batch, keys.value, keys.value_target)
        flat = batch.reshape(-1)
        kls, clips, entropies = [], [], []
        for _ in range(self.epochs):  # lines 6-8
            for idx in torch.randperm(flat.numel()).split(self.minibatch_size):
                out = loss(flat[idx])
                total = out["loss_objective"] + out["loss_critic"] + out.get("loss_entropy", 0.0)
                optimizer.zero_grad(set_to_none=True)
                total.backward()
                torch.nn.utils.clip_grad_norm_(params, self.max_grad_norm)
                optimizer.step()
                kls.append(float(out["kl_approx"]))
                clips.append(float(out["clip_fraction"]))
                entropies.append(float(out["entropy"]))
        return {
            **screened,
            "kl": kls[-1],
            "clip_fraction": sum(clips) / len(clips),
            "value_loss": critic_value_loss(self._critic_loss, flat),
            "explained_variance": explained,
            "entropy": sum(entropies) / len(entropies),
            "policy_std": policy_std(self.policy),
        }
