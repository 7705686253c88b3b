"""The learning parts of each algorithm, built from a config, and their per-batch update.

An :class:`Agent` holds the networks, losses, optimisers and (for ``trpo_exp`` and
``dual_trpo``) the novelty stage. ``agent.update(batch)`` is one iteration of the
algorithm's learning after collection:

* ``trpo``       Algorithm 1 lines 5-10: advantages, trust-region step, critic epochs.
* ``ppo``        Algorithm 2 lines 5-8 with TorchRL's ``ClipPPOLoss``.
* ``trpo_exp``   Algorithm 3: intrinsic reward, combined reward, periodic novelty-model
                 update, then TRPO on ``total_reward``.
* ``dual_trpo``  Algorithm 4: the same novelty stage, both policy steps, both critics,
                 then synchronisation.

Each returns a flat dict of numbers for ``metrics.csv``.
"""
from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from torch import nn
from torchrl.objectives import ClipPPOLoss, ValueEstimators

from curiosity_rl.modules import AutoencoderNovelty, RNDNovelty, make_gaussian_actor, make_value_network
from curiosity_rl.objectives.diagnostics import explained_variance
from curiosity_rl.objectives import DualTRPOLoss, IntrinsicAdvantage, NoveltyLoss, TRPOLoss
from curiosity_rl.transforms import NoveltyRewardTransform

__all__ = ["Agent", "NoveltyStage", "build_agent", "metric_columns"]

TRUST_REGION_COLUMNS = ["kl", "surrogate_improvement", "line_search_steps", "accepted"]
NOVELTY_COLUMNS = ["intrinsic_reward_mean", "intrinsic_reward_std", "novelty_loss", "train_return_intrinsic"]
DUAL_COLUMNS = [
    "target_kl", "target_surrogate_improvement", "target_line_search_steps", "target_accepted",
    "is_ratio_mean", "is_ratio_max", "ess", "kl_target_behavior", "synced",
    "target_value_loss", "target_explained_variance",
]


def metric_columns(algorithm: str) -> list[str]:
    """The columns of ``metrics.csv`` for ``algorithm`` (fixed for the whole run)."""
    columns = ["iteration", "frames", "wall_time_s", "fps", "rss_mb", "train_return", "train_episodes",
               "eval_return", "eval_return_std"]
    columns += TRUST_REGION_COLUMNS if algorithm != "ppo" else ["kl", "clip_fraction"]
    columns += ["value_loss", "explained_variance", "entropy"]
    if algorithm in ("trpo_exp", "dual_trpo"):
        columns += NOVELTY_COLUMNS
    if algorithm == "dual_trpo":
        columns += DUAL_COLUMNS
    return columns


def _explained_variance(batch: TensorDictBase, value_key, target_key) -> float:
    return float(explained_variance(batch.get(value_key), batch.get(target_key)))


def fit_critic(critic_loss, optimizer, batch: TensorDictBase, keys, epochs: int, minibatch_size: int) -> float:
    """Regress the critic(s) on the batch's value targets (Algorithm 1 line 10): ``epochs``
    passes of shuffled minibatches of ``critic_loss(minibatch)``; returns the mean loss of
    the last epoch. Only ``keys`` (the critics' inputs and targets) are carried into the
    minibatches: indexing the whole batch costs more than the regression step itself."""
    flat = batch.select(*keys).reshape(-1)
    n = flat.numel()
    last = []
    for _ in range(epochs):
        last = []
        for idx in torch.randperm(n).split(minibatch_size):
            optimizer.zero_grad(set_to_none=True)
            value_loss = critic_loss(flat[idx])
            value_loss.backward()
            optimizer.step()
            last.append(value_loss.detach())
    return float(torch.stack(last).mean())


class NoveltyStage:
    """Intrinsic reward and online novelty-model training (Algorithm 3 lines 5-7).

    ``annotate(batch)`` writes ``("next", "intrinsic_reward")`` and
    ``("next", "total_reward")`` = r + β·r_int with one batched pass of
    :class:`NoveltyRewardTransform`; ``train(batch)`` runs ``update_epochs`` Adam steps of
    :class:`NoveltyLoss` on the batch's next observations.
    """

    def __init__(self, cfg, obs_dim: int):
        novelty = cfg.novelty
        if novelty.model == "rnd":
            model = RNDNovelty(obs_dim, hidden_sizes=tuple(novelty.hidden_sizes), embedding_dim=novelty.embedding_dim)
        else:
            model = AutoencoderNovelty(obs_dim, hidden_sizes=tuple(novelty.hidden_sizes))
        self.model = model
        self.transform = NoveltyRewardTransform(
            model,
            normalization=novelty.normalization,
            gamma=novelty.gamma,
            beta=novelty.beta,
            total_reward_key="total_reward",
            # a separate intrinsic stream may be non-episodic; the combined reward is not
            episodic_return_filter=novelty.episodic if novelty.intrinsic_critic else True,
        )
        # statistics are merged once per batch in train(), not once per epoch
        self.loss = NoveltyLoss(model, update_fraction=novelty.update_fraction, update_obs_stats=False)
        self.optimizer = torch.optim.Adam(model.parameters(), lr=novelty.lr)
        self.update_every = novelty.update_every
        self.update_epochs = novelty.update_epochs
        self._episode_intrinsic: torch.Tensor | None = None
        # with novelty.intrinsic_critic: its own critic and advantage stream (set by build_agent)
        self.stream: IntrinsicAdvantage | None = None

    def annotate(self, batch: TensorDictBase) -> dict:
        self.transform(batch)
        intrinsic = batch.get(("next", "intrinsic_reward"))
        return {
            "intrinsic_reward_mean": float(intrinsic.mean()),
            "intrinsic_reward_std": float(intrinsic.std()) if intrinsic.numel() > 1 else 0.0,
            "train_return_intrinsic": self._finished_episode_intrinsic(batch),
        }

    def _finished_episode_intrinsic(self, batch: TensorDictBase) -> float:
        """Mean β-weighted intrinsic return of the episodes that ended in this batch
        (running per-env sums carried across batches)."""
        bonus = (self.transform.beta * batch.get(("next", "intrinsic_reward"))).squeeze(-1)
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
        self.loss.update_obs_stats(batch)
        losses = []
        for _ in range(self.update_epochs):
            self.optimizer.zero_grad(set_to_none=True)
            loss = self.loss(batch)["loss_novelty"]
            loss.backward()
            self.optimizer.step()
            losses.append(loss.item())
        return sum(losses) / len(losses)

    def modules(self) -> dict[str, nn.Module]:
        out = {"novelty_model": self.model, "novelty_transform": self.transform}
        if self.stream is not None:
            out["intrinsic_stream"] = self.stream
        return out

    def optimizers(self) -> dict:
        return {"novelty": self.optimizer}


@dataclass
class Agent:
    """Everything that learns in a run.

    Attributes:
        algorithm: ``trpo`` | ``ppo`` | ``trpo_exp`` | ``dual_trpo``.
        policy: the policy that is evaluated, saved as the checkpoint's ``"policy"`` and
            returned (the target policy π for Dual TRPO).
        collect_policy: the policy the collector runs (the behaviour policy μ for Dual TRPO).
        loss: the loss module (``TRPOLoss``, ``ClipPPOLoss`` or ``DualTRPOLoss``).
    """

    algorithm: str
    cfg: object
    policy: nn.Module
    collect_policy: nn.Module
    loss: nn.Module
    optimizers: dict
    novelty: NoveltyStage | None = None
    iteration: int = 0

    # ------------------------------------------------------------------ state
    def modules(self) -> dict[str, nn.Module]:
        out = {"loss": self.loss}
        if self.novelty is not None:
            out.update(self.novelty.modules())
        return out

    def all_optimizers(self) -> dict:
        out = dict(self.optimizers)
        if self.novelty is not None:
            out.update(self.novelty.optimizers())
        return out

    def state_dict(self) -> dict:
        return {
            "modules": {k: m.state_dict() for k, m in self.modules().items()},
            "optimizers": {k: o.state_dict() for k, o in self.all_optimizers().items()},
        }

    def load_state_dict(self, state: dict) -> None:
        for k, m in self.modules().items():
            m.load_state_dict(state["modules"][k])
        for k, o in self.all_optimizers().items():
            o.load_state_dict(state["optimizers"][k])

    # ---------------------------------------------------------------- update
    def update(self, batch: TensorDictBase) -> dict:
        """One iteration of learning on a collected batch (see the module docstring)."""
        self.iteration += 1
        row: dict = {}
        if self.novelty is not None:
            row.update(self.novelty.annotate(batch))  # Alg. 3 lines 5-6 / Alg. 4 lines 5-7
            if self.iteration % self.novelty.update_every == 0:  # Alg. 3 line 7 / Alg. 4 line 8
                row["novelty_loss"] = self.novelty.train(batch)
        if self.algorithm == "ppo":
            row.update(self._ppo_update(batch))
        elif self.algorithm == "dual_trpo":
            row.update(self._dual_update(batch))
        else:
            row.update(self._trpo_update(batch))
        return row

    def _add_intrinsic_stream(self, batch: TensorDictBase) -> None:
        """Â ← Â_ext + β·Â_int when the intrinsic reward has its own critic (Burda et al.)."""
        if self.novelty is not None and self.novelty.stream is not None:
            self.novelty.stream(batch)

    def _with_intrinsic_critic(self, critic_loss, keys: list):
        """The critic regression, plus V_int's when there is an intrinsic stream."""
        stream = None if self.novelty is None else self.novelty.stream
        if stream is None:
            return critic_loss, keys
        return (lambda mb: critic_loss(mb) + stream.loss_critic(mb)), [*keys, stream.value_target_key]

    def _trpo_update(self, batch: TensorDictBase) -> dict:
        value = self.cfg.value
        keys = self.loss.tensor_keys
        with torch.no_grad():
            self.loss.value_estimator(batch)  # Alg. 1 lines 5-6
            self._add_intrinsic_stream(batch)
        explained = _explained_variance(batch, keys.value, keys.value_target)
        info = self.loss.trust_region_step(batch)  # lines 7-9
        critic_loss, critic_keys = self._with_intrinsic_critic(
            self.loss.loss_critic, [*self.loss.critic_network.in_keys, keys.value_target]
        )
        value_loss = fit_critic(critic_loss, self.optimizers["critic"], batch, critic_keys, value.epochs,
                                value.minibatch_size)
        return {
            "kl": float(info["kl"]),
            "surrogate_improvement": float(info["surrogate_improvement"]),
            "line_search_steps": int(info["line_search_steps"]),
            "accepted": int(info["accepted"]),
            "value_loss": value_loss,
            "explained_variance": explained,
            "entropy": float(info["entropy"]),
        }

    def _dual_update(self, batch: TensorDictBase) -> dict:
        value = self.cfg.value
        keys = self.loss.tensor_keys
        with torch.no_grad():
            self.loss.value_estimator(batch)  # Alg. 4 lines 9-10 and 13-14
            self._add_intrinsic_stream(batch)  # behaviour only
        explained = _explained_variance(batch, keys.value, keys.value_target)
        explained_target = _explained_variance(batch, keys.target_value, keys.target_value_target)
        info = self.loss.trust_region_step(batch)  # lines 11-12 and 15-16 (policy steps)
        critic_loss, critic_keys = self._with_intrinsic_critic(
            self.loss.loss_critic,
            [*self.loss.behavior_critic.in_keys, *self.loss.target_critic.in_keys, keys.value_target,
             keys.target_value_target],
        )
        fit_critic(critic_loss, self.optimizers["critic"], batch, set(critic_keys), value.epochs,
                   value.minibatch_size)
        with torch.no_grad():
            flat = batch.reshape(-1)
            behavior_value_loss = self.loss.behavior_loss.loss_critic(flat)
            target_value_loss = self.loss.target_loss.loss_critic(flat)
        sync = self.loss.synchronize(batch)  # line 17
        return {
            "kl": float(info["behavior_kl"]),
            "surrogate_improvement": float(info["behavior_surrogate_improvement"]),
            "line_search_steps": int(info["behavior_line_search_steps"]),
            "accepted": int(info["behavior_accepted"]),
            "value_loss": float(behavior_value_loss),
            "explained_variance": explained,
            "entropy": float(info["target_entropy"]),
            "target_kl": float(info["target_kl"]),
            "target_surrogate_improvement": float(info["target_surrogate_improvement"]),
            "target_line_search_steps": int(info["target_line_search_steps"]),
            "target_accepted": int(info["target_accepted"]),
            "is_ratio_mean": float(info["is_ratio_mean"]),
            "is_ratio_max": float(info["is_ratio_max"]),
            "ess": float(info["ess"]),
            "kl_target_behavior": float(sync["kl_target_behavior"]),
            "synced": int(sync["synced"]),
            "target_value_loss": float(target_value_loss),
            "target_explained_variance": explained_target,
        }

    def _ppo_update(self, batch: TensorDictBase) -> dict:
        ppo = self.cfg.ppo
        optimizer = self.optimizers["ppo"]
        params = [p for g in optimizer.param_groups for p in g["params"]]
        with torch.no_grad():
            self.loss.value_estimator(batch)
        explained = _explained_variance(batch, "state_value", "value_target")
        flat = batch.reshape(-1)
        kls, clips, value_losses, entropies = [], [], [], []
        for _ in range(ppo.epochs):
            for idx in torch.randperm(flat.numel()).split(ppo.minibatch_size):
                out = self.loss(flat[idx])
                total = out["loss_objective"] + out["loss_critic"] + out.get("loss_entropy", 0.0)
                optimizer.zero_grad(set_to_none=True)
                total.backward()
                torch.nn.utils.clip_grad_norm_(params, ppo.max_grad_norm)
                optimizer.step()
                kls.append(float(out["kl_approx"]))
                clips.append(float(out["clip_fraction"]))
                value_losses.append(out["loss_critic"].item())
                entropies.append(float(out["entropy"]))
        return {
            "kl": kls[-1],
            "clip_fraction": sum(clips) / len(clips),
            "value_loss": sum(value_losses) / len(value_losses),
            "explained_variance": explained,
            "entropy": sum(entropies) / len(entropies),
        }


def build_agent(cfg, env) -> Agent:
    """Networks, loss, optimisers (and novelty stage) for ``cfg.algorithm`` on ``env``."""
    model, trpo, value = cfg.model, cfg.trpo, cfg.value
    net_kwargs = dict(hidden_sizes=tuple(model.hidden_sizes), activation=model.activation)
    obs_spec, act_spec = env.observation_spec, env.action_spec
    if len(env.batch_size):  # batched env: the networks see one env's spec
        obs_spec = obs_spec[(0,) * len(env.batch_size)]
        act_spec = act_spec[(0,) * len(env.batch_size)]

    def actor():
        return make_gaussian_actor(obs_spec, act_spec, init_log_std=model.init_log_std, **net_kwargs)

    trust_region = dict(
        max_kl=trpo.max_kl,
        cg_iters=trpo.cg_iters,
        cg_damping=trpo.cg_damping,
        backtrack_coef=trpo.backtrack_coef,
        max_backtracks=trpo.max_backtracks,
        normalize_advantage=trpo.normalize_advantage,
        loss_critic_type=value.loss_type,
        fvp_subsample=trpo.fvp_subsample,
    )
    gae = dict(gamma=value.gamma, lmbda=value.lmbda)
    obs_dim = int(obs_spec["observation"].shape[-1])
    novelty = NoveltyStage(cfg, obs_dim) if cfg.algorithm in ("trpo_exp", "dual_trpo") else None
    intrinsic_critic_params = []
    if novelty is not None and cfg.novelty.intrinsic_critic:
        novelty.stream = IntrinsicAdvantage(
            make_value_network(obs_spec, out_key="intrinsic_state_value", **net_kwargs),
            beta=cfg.novelty.beta, gamma=cfg.novelty.gamma, lmbda=value.lmbda, episodic=cfg.novelty.episodic,
            loss_critic_type=value.loss_type,
        )
        intrinsic_critic_params = list(novelty.stream.critic.parameters())

    if cfg.algorithm == "ppo":
        policy, critic = actor(), make_value_network(obs_spec, **net_kwargs)
        loss = ClipPPOLoss(
            policy, critic, clip_epsilon=cfg.ppo.clip_epsilon, entropy_coeff=cfg.ppo.entropy_coeff,
            normalize_advantage=True, loss_critic_type=value.loss_type,
        )
        loss.make_value_estimator(ValueEstimators.GAE, **gae)
        optimizer = torch.optim.Adam(loss.parameters(), lr=cfg.ppo.lr)
        return Agent(cfg.algorithm, cfg, policy, policy, loss, {"ppo": optimizer})

    if cfg.algorithm == "dual_trpo":
        dual = cfg.dual
        target_actor, behavior_actor = actor(), actor()
        loss = DualTRPOLoss(
            behavior_actor,
            make_value_network(obs_spec, **net_kwargs),
            target_actor,
            make_value_network(obs_spec, out_key="target_state_value", **net_kwargs),
            is_clip=dual.is_clip,
            target_value_estimator=dual.target_value_estimator,
            sync_every=dual.sync_every,
            sync_kl=dual.sync_kl,
            sync_critic=dual.sync_critic,
            behavior_kl_coef=dual.behavior_kl_coef,
            ess_min=dual.ess_min,
            **trust_region,
        )
        if novelty.stream is not None:  # the behaviour's own critic learns the extrinsic part only
            loss.set_keys(total_reward=loss.tensor_keys.reward)
        loss.make_value_estimator(ValueEstimators.GAE, **gae)
        critics = [*loss.behavior_critic.parameters(), *loss.target_critic.parameters(), *intrinsic_critic_params]
        optimizer = torch.optim.Adam(critics, lr=value.lr)
        return Agent(cfg.algorithm, cfg, target_actor, behavior_actor, loss, {"critic": optimizer}, novelty)

    policy, critic = actor(), make_value_network(obs_spec, **net_kwargs)
    loss = TRPOLoss(policy, critic, **trust_region)
    if novelty is not None and novelty.stream is None:  # trpo_exp: the unmodified loss reads r + β·r_int
        loss.set_keys(reward="total_reward")
    loss.make_value_estimator(ValueEstimators.GAE, **gae)
    optimizer = torch.optim.Adam([*critic.parameters(), *intrinsic_critic_params], lr=value.lr)
    return Agent(cfg.algorithm, cfg, policy, policy, loss, {"critic": optimizer}, novelty)
