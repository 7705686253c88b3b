"""The novelty stage of TRPO-EXP and Dual TRPO: intrinsic reward and online novelty-model training.

It also names the rewards a batch carries (under ``"next"``), which the algorithms' builders
assign to the critics (:func:`curiosity_rl.algorithms.trpo_exp.agent.critic_reward`):

* ``REWARD``            the env's extrinsic reward r;
* ``INTRINSIC_REWARD``  the novelty bonus r_int, written by :meth:`NoveltyStage.annotate`;
* ``TOTAL_REWARD``      r + β·r_int, written by :meth:`NoveltyStage.annotate`.
"""
from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torch import nn
from torchrl.envs.transforms import Transform

from curiosity_rl.errors import ConfigError
from curiosity_rl.modules import AutoencoderNovelty, NoveltyModel, ObservationFeatures, RNDNovelty, SimHashNovelty
from curiosity_rl.objectives import NoveltyLoss
from curiosity_rl.transforms import NoveltyRewardTransform

__all__ = ["NoveltyStage", "build_novelty_model", "REWARD", "INTRINSIC_REWARD", "TOTAL_REWARD"]

REWARD, INTRINSIC_REWARD, TOTAL_REWARD = "reward", "intrinsic_reward", "total_reward"


def build_novelty_model(novelty, obs_dim: int) -> NoveltyModel:
    """The model ``novelty.model`` names (``"ae"``, ``"rnd"`` or ``"simhash"``), sized from the group;
    with ``novelty.features``, on those observation features only (:class:`ObservationFeatures`)."""
    features = getattr(novelty, "features", None)
    if features is not None:
        if any(not 0 <= f < obs_dim for f in features):
            raise ConfigError(f"novelty.features: indices must lie in [0, {obs_dim}) for this task's {obs_dim} "
                              f"observation features, got {list(features)}")
        return ObservationFeatures(_model(novelty, len(features)), features, obs_dim)
    return _model(novelty, obs_dim)


def _model(novelty, obs_dim: int) -> NoveltyModel:
    if novelty.model == "rnd":
        return RNDNovelty(obs_dim, hidden_sizes=tuple(novelty.hidden_sizes), embedding_dim=novelty.embedding_dim)
    if novelty.model == "simhash":
        return SimHashNovelty(obs_dim, bits=novelty.simhash_bits)
    return AutoencoderNovelty(obs_dim, hidden_sizes=tuple(novelty.hidden_sizes))


class NoveltyStage:
    """Intrinsic reward and online novelty-model training (Algorithm 3 lines 5-7).

    ``reward_scale`` is the training env's :class:`~curiosity_rl.transforms.RunningRewardScale`
    (``env.normalize_reward``), or ``None``; with ``novelty.scale_with_reward`` (the default) the
    bonus is divided by its divisor too (see :class:`NoveltyRewardTransform`), so β keeps its
    meaning whether or not the extrinsic reward is scaled.

    ``annotate(batch)`` writes ``("next", "intrinsic_reward")`` and
    ``("next", "total_reward")`` = r + β·r_int with one batched pass of
    :class:`NoveltyRewardTransform`; ``train(batch)`` runs ``update_epochs`` Adam steps of
    :class:`NoveltyLoss` on the batch's next observations, and is due on the iterations
    :meth:`due` says. :meth:`update` runs both for one collected batch: the reward, then the
    training step. A count model (:attr:`~curiosity_rl.modules.NoveltyModel.counts_visits`,
    ``novelty.model=simhash``) has no optimiser: its training step is one
    :meth:`~curiosity_rl.modules.SimHashNovelty.count` of the batch, taken *before* the reward,
    so that the batch's bonus counts the batch (Tang et al. 2017, Algorithm 1 lines 6-8).
    """

    def __init__(self, cfg, obs_dim: int, reward_scale: Transform | None = None):
        novelty = cfg.novelty
        model = build_novelty_model(novelty, obs_dim)
        self.model = model
        self.transform = NoveltyRewardTransform(
            model,
            out_keys=[INTRINSIC_REWARD],
            reward_key=REWARD,
            total_reward_key=TOTAL_REWARD,
            normalization=novelty.normalization,
            gamma=novelty.gamma,
            beta=novelty.beta,
            # a separate intrinsic stream may be non-episodic; the combined reward is not
            episodic_return_filter=novelty.episodic if novelty.intrinsic_critic else True,
            # env.normalize_reward: the bonus shares the extrinsic reward's divisor (novelty.scale_with_reward)
            reward_scale=reward_scale if novelty.scale_with_reward else None,
        )
        # statistics are merged once per batch in train(), not once per epoch
        self.loss = NoveltyLoss(model, update_fraction=novelty.update_fraction, update_obs_stats=False)
        self.optimizer = None if model.counts_visits else torch.optim.Adam(model.parameters(), lr=novelty.lr)
        self.beta = novelty.beta
        self.update_every = novelty.update_every
        self.update_epochs = novelty.update_epochs
        self._episode_intrinsic: torch.Tensor | None = None

    def due(self, iteration: int) -> bool:
        """Whether the novelty model trains on iteration ``iteration`` (1-based, the loop's count)."""
        return iteration % self.update_every == 0

    def update(self, batch: TensorDictBase, clean: TensorDictBase, iteration: int) -> dict:
        """One collected batch: its intrinsic reward and, when :meth:`due`, the model's training step
        on ``clean`` (the batch's finite transitions), after the reward for a learned model and before
        it for a count model. Returns the stage's columns of the metrics row."""
        row = {}
        due = self.due(iteration)
        if due and self.model.counts_visits:
            row["novelty_loss"] = self.train(clean)
        row.update(self.annotate(batch))
        if due and not self.model.counts_visits:
            row["novelty_loss"] = self.train(clean)
        return row

    def annotate(self, batch: TensorDictBase) -> dict:
        self.transform(batch)
        intrinsic = batch.get(("next", INTRINSIC_REWARD))
        return {
            "intrinsic_reward_mean": float(intrinsic.mean()),
            "intrinsic_reward_std": float(intrinsic.std()) if intrinsic.numel() > 1 else 0.0,
            "train_return_intrinsic": self._finished_episode_intrinsic(batch),
        }

    def _finished_episode_intrinsic(self, batch: TensorDictBase) -> float:
        """Mean β-weighted intrinsic return of the episodes that ended in this batch
        (running per-env sums carried across batches)."""
        bonus = (self.transform.beta * batch.get(("next", INTRINSIC_REWARD))).squeeze(-1)
        done = batch.get(("next", "done")).squeeze(-1)
        bonus, done = bonus.reshape(-1, bonus.shape[-1]), done.reshape(-1, done.shape[-1])
        if self._episode_intrinsic is None or self._episode_intrinsic.shape[0] != bonus.shape[0]:
            self._episode_intrinsic = torch.zeros(bonus.shape[0])
        finished = []
        running = self._episode_intrinsic
        for t in range(bonus.shape[1]):
            running = running + bonus[:, t]
            if done[:, t].any():
                finished.extend(running[done[:, t]].tolist())
                running = torch.where(done[:, t], torch.zeros_like(running), running)
        self._episode_intrinsic = running
        return sum(finished) / len(finished) if finished else float("nan")

    def train(self, batch: TensorDictBase) -> float:
        """The model's training step on ``batch``; returns its mean loss (a count model: the batch's
        mean novelty 1/sqrt(n) once counted)."""
        self.loss.update_obs_stats(batch)
        if self.optimizer is None:
            obs = batch.get(self.loss.tensor_keys.next_observation)
            self.model.count(obs)
            return float(self.model.loss(obs))
        losses = []
        for _ in range(self.update_epochs):
            self.optimizer.zero_grad(set_to_none=True)
            loss = self.loss(batch)["loss_novelty"]
            loss.backward()
            self.optimizer.step()
            losses.append(loss.item())
        return sum(losses) / len(losses)

    def modules(self) -> dict[str, nn.Module]:
        return {"novelty_model": self.model, "novelty_transform": self.transform}

    def optimizers(self) -> dict:
        return {} if self.optimizer is None else {"novelty": self.optimizer}
