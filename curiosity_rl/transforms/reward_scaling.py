"""Reward scaling by the running standard deviation of the discounted return, as a TorchRL transform.

:func:`curiosity_rl.envs.make_env` appends :class:`RunningRewardScale` to the training env's
transform stack (``env.normalize_reward``), after :class:`~torchrl.envs.RewardSum` so that
``episode_reward`` stays the raw extrinsic return; checkpoints hold its ``state_dict`` as
``reward_scale``. The evaluation env never scales.
"""
from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Composite, Unbounded
from torchrl.envs.transforms import Transform

from curiosity_rl.modules.running_stats import RunningMeanStd

__all__ = ["RunningRewardScale"]


class RunningRewardScale(Transform):
    """Divide the reward by the running std of the discounted return, clipped to ``±clip``.

    The "reward scaling" of Engstrom et al. 2020, *Implementation Matters in Deep Policy
    Gradients: A Case Study on PPO and TRPO* (ICLR 2020, sec. 3 and appendix A.2), also the
    ``norm_reward=True`` of stable-baselines3's ``VecNormalize``. Each env copy keeps a
    discounted return accumulator ``R_t = gamma * R_{t-1} + r_t``, reset to 0 after the
    step that ends the copy's episode (``"done"``) and when the copy is reset; every
    ``R_t`` updates a running variance, and the output is

        ``clamp(r_t / sqrt(var(R) + var_epsilon), -clip, clip)``

    with no mean subtraction (the sign of the reward, and so which outcomes are better,
    is kept).

    The statistics (a :class:`~curiosity_rl.modules.running_stats.RunningMeanStd` under
    ``self.stats``, in float64; buffers ``stats.mean``, ``stats.var``, ``stats.count`` in
    ``state_dict``) and the accumulators (buffer ``returns``, one per env copy, shaped like
    the reward; created at the first step) are updated in ``env.step`` / ``env.reset``
    only while the transform is in training mode; ``.eval()`` freezes both. The step's
    reward is scaled with the statistics *including* its own ``R_t``. On a partial reset
    (``"_reset"`` mask) only the reset copies' accumulators go back to 0.

    Non-finite rewards (NaN, ±inf) are neither accumulated (that copy's ``R`` is left as it
    was) nor counted in the statistics, and stay non-finite in the output (not clipped), so
    that a :class:`~curiosity_rl.transforms.NonFiniteGuard` after it still sees and flags
    them (in :func:`~curiosity_rl.envs.make_env` the guard runs first and they arrive as 0).

    Calling the transform on a tensordict (``scale(td)``, e.g. a collected batch) scales
    ``in_keys`` at the root and under ``"next"`` with the current statistics and never
    updates the statistics or the accumulators.

    Args:
        gamma: discount of the return accumulator (use the agent's ``value.gamma``).
        in_keys: the reward entry to scale, one key (default ``["reward"]``).
        out_keys: where to write it (default: in place).
        clip: scaled rewards are clamped to ``[-clip, clip]``.
        epsilon: initial pseudo-count of the statistics (as :class:`RunningObservationNorm`).
        var_epsilon: added to the variance under the square root.

    Examples:
        >>> from tensordict import TensorDict
        >>> scale = RunningRewardScale(gamma=0.99)
        >>> _ = scale.stats.var.fill_(4.0)  # as if var(R) had been measured as 4
        >>> td = TensorDict(next=TensorDict(reward=torch.tensor([[3.0], [-50.0]]), batch_size=[2]), batch_size=[2])
        >>> scale(td)["next", "reward"].flatten().tolist()
        [1.5, -10.0]
    """

    def __init__(
        self,
        gamma: float,
        in_keys: list | None = None,
        out_keys: list | None = None,
        clip: float = 10.0,
        epsilon: float = 1e-4,
        var_epsilon: float = 1e-8,
    ):
        in_keys = ["reward"] if in_keys is None else list(in_keys)
        out_keys = list(in_keys) if out_keys is None else list(out_keys)
        if len(in_keys) != 1 or len(out_keys) != 1:
            raise ValueError(f"{type(self).__name__} scales one reward key, got in_keys={in_keys}, out_keys={out_keys}")
        if not 0.0 <= float(gamma) <= 1.0:
            raise ValueError(f"gamma must be in [0, 1], got {gamma}")
        super().__init__(in_keys=in_keys, out_keys=out_keys)
        self.gamma = float(gamma)
        self.clip = float(clip)
        self.var_epsilon = float(var_epsilon)
        self.stats = RunningMeanStd((), epsilon=epsilon).to(torch.float64)
        # one accumulator per env copy, shaped like the reward; empty until the first step
        self.register_buffer("returns", torch.zeros(0, dtype=torch.float64))

    # -- pure scaling (works on any batch) --------------------------------------------
    def divisor(self) -> float:
        """The current divisor of the rewards, ``sqrt(var(R) + var_epsilon)``: what a reward
        scaled now is divided by (before the clip). A
        :class:`~curiosity_rl.transforms.NoveltyRewardTransform` given this scaler divides its
        bonus by the same number (its ``reward_scale`` argument)."""
        return (float(self.stats.var) + self.var_epsilon) ** 0.5

    def _apply_transform(self, reward: torch.Tensor) -> torch.Tensor:
        out = reward.div(self.divisor()).clamp_(-self.clip, self.clip)
        finite = torch.isfinite(reward)
        if not bool(finite.all()):  # keep NaN / inf visible to the guard downstream
            out = torch.where(finite, out, reward)
        return out

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Scale ``in_keys`` at the root and under ``"next"`` (a collected batch); no update."""
        in_key, out_key = self.in_keys[0], self.out_keys[0]
        found = False
        for prefix in ((), ("next",)):
            src = (*prefix, *((in_key,) if isinstance(in_key, str) else in_key))
            reward = tensordict.get(src, None)
            if reward is not None:
                found = True
                tensordict.set((*prefix, *((out_key,) if isinstance(out_key, str) else out_key)),
                               self._apply_transform(reward))
        if not found and not self.missing_tolerance:
            raise KeyError(f"{type(self).__name__}: {in_key!r} not found in {tensordict}")
        return tensordict

    # -- env hooks: accumulate and update (if training), then scale -----------------
    def _batch_mask(self, mask: torch.Tensor) -> torch.Tensor:
        """A ``"_reset"`` / ``"done"`` mask broadcast to the accumulators' shape."""
        mask = mask.to(torch.bool)
        while mask.ndim > self.returns.ndim:
            mask = mask.any(-1)
        while mask.ndim < self.returns.ndim:
            mask = mask.unsqueeze(-1)
        return mask.expand_as(self.returns)

    def _update(self, reward: torch.Tensor, done: torch.Tensor | None) -> None:
        if not self.training:
            return
        # ``self.training`` (this object's flag) is authoritative: TorchRL's spec machinery
        # makes shallow clones of transforms (``Transform.clone`` shares sub-modules) and
        # puts them in eval mode, which flips the shared ``stats`` module's own flag.
        if not self.stats.training:
            self.stats.train(True)
        if self.returns.shape != reward.shape:  # first step (or a different number of copies)
            self.returns = torch.zeros(reward.shape, dtype=torch.float64, device=reward.device)
        finite = torch.isfinite(reward)
        r = reward.detach().to(torch.float64)
        if bool(finite.all()):
            self.returns.mul_(self.gamma).add_(r)
            self.stats.update(self.returns)
        else:  # a non-finite reward leaves its copy's accumulator alone and is not counted
            self.returns.copy_(torch.where(finite, self.returns * self.gamma + r, self.returns))
            self.stats.update(self.returns[finite])
        if done is not None:
            self.returns.masked_fill_(self._batch_mask(done), 0.0)

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        in_key, out_key = self.in_keys[0], self.out_keys[0]
        reward = next_tensordict.get(in_key, None)
        if reward is None:
            if self.missing_tolerance:
                return next_tensordict
            raise KeyError(f"{type(self).__name__}: {in_key!r} not found in {next_tensordict}")
        self._update(reward, next_tensordict.get("done", None))
        next_tensordict.set(out_key, self._apply_transform(reward))
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        if not self.training or self.returns.numel() == 0:
            return tensordict_reset
        mask = None
        if tensordict is not None and "_reset" in tensordict.keys():
            mask = tensordict.get("_reset")
        if mask is None:
            self.returns.zero_()
        else:
            self.returns.masked_fill_(self._batch_mask(mask), 0.0)
        return tensordict_reset

    def _load_from_state_dict(self, state_dict, prefix, *args, **kwargs):
        # the accumulators' shape is the env's (set at the first step): take the saved one
        saved = state_dict.get(prefix + "returns")
        if saved is not None and saved.shape != self.returns.shape:
            self.returns = torch.zeros(saved.shape, dtype=self.returns.dtype, device=self.returns.device)
        super()._load_from_state_dict(state_dict, prefix, *args, **kwargs)

    def transform_reward_spec(self, reward_spec: Composite) -> Composite:
        in_key, out_key = self.in_keys[0], self.out_keys[0]
        spec = reward_spec[in_key]
        reward_spec[out_key] = Unbounded(shape=spec.shape, dtype=spec.dtype, device=spec.device)
        return reward_spec

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(keys={self.in_keys}, gamma={self.gamma}, clip={self.clip}, "
                f"training={self.training})")
