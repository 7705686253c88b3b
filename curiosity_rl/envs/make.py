"""The env builders: :func:`make_env` (training / evaluation env), :func:`make_eval_env`
(a frozen single-copy evaluation env), :func:`get_obs_norm`, :func:`get_reward_scale` and
:func:`env_spec_dims`.

The transform stack and the vectorisation modes are described in :mod:`curiosity_rl.envs`.
"""
from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from typing import Any

import torch
from torchrl.envs import (
    Compose,
    DoubleToFloat,
    EnvBase,
    RewardSum,
    SerialEnv,
    StepCounter,
    Transform,
    TransformedEnv,
)

from curiosity_rl.envs.base_env import gymnasium_copy, make_base_env
from curiosity_rl.envs.dm_control import dmc_flatten_transforms
from curiosity_rl.envs.vectorize import resolve_vectorization, vector_env
from curiosity_rl.transforms.action_clip import ClipActionToSpec
from curiosity_rl.transforms.nonfinite import NonFiniteGuard
from curiosity_rl.transforms.observation_norm import RunningObservationNorm
from curiosity_rl.transforms.reward_scaling import RunningRewardScale

__all__ = ["OBS_KEY", "make_env", "make_eval_env", "get_obs_norm", "get_reward_scale", "env_spec_dims"]

OBS_KEY = "observation"


def _get(cfg: Any, name: str, default: Any = None) -> Any:
    if isinstance(cfg, Mapping):
        return cfg.get(name, default)
    return getattr(cfg, name, default)


def make_env(env_cfg: Any, seed: int, *, train: bool = True, gamma: float | None = None) -> TransformedEnv:
    """Build, seed and return the (possibly batched) training or evaluation env.

    Args:
        env_cfg: an :class:`~curiosity_rl.training.config.EnvConfig` (or any object /
            mapping with ``backend``, ``name``, ``num_envs``, ``normalize_obs``,
            ``max_episode_steps`` and optionally ``sparse_threshold`` (a ``Sparse<Task>-v5``'s
            threshold on the torso's x), ``vectorization``: ``"auto"`` (default),
            ``"serial"`` or ``"gym_sync"``; see :mod:`curiosity_rl.envs`; and
            ``normalize_reward``, default ``False``).
        seed: seed of the env (``env.set_seed(seed)``; copy ``i`` of a batched env gets
            the ``i``-th seed of TorchRL's seed chain, in both vectorization modes). Rollouts are reproducible for a
            given seed (and torch RNG state of the policy) on one machine.
        train: when ``False`` the observation normaliser (and reward scaler) is created in
            eval mode (frozen).
        gamma: discount of the reward scaler's return accumulator (the agent's
            ``value.gamma``); required when ``normalize_reward`` is on.

    Returns:
        A :class:`~torchrl.envs.TransformedEnv` with batch size ``[]`` (``num_envs == 1``)
        or ``[num_envs]``.

    Examples:
        >>> from curiosity_rl.training.config import EnvConfig
        >>> env = make_env(EnvConfig(backend="dmc", name="walker-walk", num_envs=2), seed=0)
        >>> env.batch_size, env.observation_spec["observation"].shape
        (torch.Size([2]), torch.Size([2, 24]))
    """
    backend = _get(env_cfg, "backend", "gym")
    name = _get(env_cfg, "name")
    num_envs = int(_get(env_cfg, "num_envs", 1))
    normalize_obs = bool(_get(env_cfg, "normalize_obs", True))
    normalize_reward = bool(_get(env_cfg, "normalize_reward", False))
    if normalize_reward and gamma is None:
        raise ValueError("normalize_reward needs the discount of the return accumulator: make_env(..., gamma=...)")
    max_steps = _get(env_cfg, "max_episode_steps", None)
    if num_envs < 1:
        raise ValueError(f"num_envs must be >= 1, got {num_envs}")

    action_repeat = int(_get(env_cfg, "action_repeat", 1))
    if action_repeat < 1:
        raise ValueError(f"action_repeat must be >= 1, got {action_repeat}")
    mode = resolve_vectorization(_get(env_cfg, "vectorization", "auto"))
    # every copy built from gymnasium (flat dm-control observations) or through TorchRL's own
    # GymEnv / DMControlEnv (dm-control entries flattened below)
    gymnasium_path = action_repeat > 1 or (num_envs > 1 and mode in ("gym_sync", "gym_async"))

    threshold = _get(env_cfg, "sparse_threshold", None)
    task_kwargs = {} if threshold is None else {"threshold": float(threshold)}  # a Sparse<Task>-v5's x to pass
    factory = functools.partial(make_base_env, backend, name, max_steps, action_repeat, task_kwargs)
    if num_envs == 1:
        base = factory()
    elif mode in ("gym_sync", "gym_async"):
        # Speed (BENCHMARKS.md, "Throughput" and "Where a collection batch goes"; Hopper-v5, our
        # actor, 8 copies, a 2-core host): collection (``collector.engine: auto``) at 3,882
        # frames/s, 0.83 of the raw simulator's steps/s; gym_async (a worker process per copy)
        # at 0.52 of it against gym_sync's 0.81.
        # Auto-reset is disabled: TorchRL resets finished copies (``_reset`` mask ->
        # ``reset(options={"reset_mask": ...})``), and a copy stepped after its end without
        # a reset makes gymnasium raise instead of silently continuing.
        base = vector_env(gymnasium_copy(backend, name, max_steps, action_repeat, task_kwargs), num_envs,
                          asynchronous=mode == "gym_async")
    else:
        # SerialEnv rather than GymEnv(name, num_envs=n): GymEnv's vectorised form is a
        # gymnasium AsyncVectorEnv (spawned worker processes, ~3 s start-up per env, and a
        # `if __name__ == "__main__"` guard needed in scripts), and on a 2-core host copies in
        # worker processes collect at 0.52 of the raw simulator against 0.81 in process
        # (gym_async against gym_sync, BENCHMARKS.md "Where a collection batch goes").
        # SerialEnv also works for dm-control.
        base = SerialEnv(num_envs, factory)

    transforms: list[Transform] = []
    if backend == "dmc" and not gymnasium_path:  # the gymnasium path is flat already
        transforms += dmc_flatten_transforms(base, OBS_KEY)
    transforms.append(DoubleToFloat())
    # the policy samples unbounded Gaussian actions; only the copy sent to the simulator
    # is clipped to the action bounds, the batch keeps the sampled action
    transforms.append(ClipActionToSpec())
    env = TransformedEnv(base, Compose(*transforms))
    if normalize_obs:
        obs_spec = env.observation_spec[OBS_KEY]
        shape = obs_spec.shape[len(env.batch_size):]
        env.append_transform(RunningObservationNorm(shape))
    # NaN / inf observations and rewards become 0 (and are flagged) before the policy, the
    # step counter and the episode return see them (curiosity_rl.algorithms.nonfinite)
    env.append_transform(NonFiniteGuard([OBS_KEY, "reward"]))
    # max_episode_steps counts simulator steps: ceil(T / k) policy steps (gymnasium's own
    # TimeLimit, inside the repeat, ends the same step; the dm-control path relies on this one)
    env.append_transform(StepCounter(max_steps=None if max_steps is None else -(-int(max_steps) // action_repeat)))
    env.append_transform(RewardSum(in_keys=["reward"], out_keys=["episode_reward"]))
    if normalize_reward:
        # after RewardSum: episode_reward (the logged train return) stays the raw return
        env.append_transform(RunningRewardScale(gamma=float(gamma), in_keys=["reward"]))
    # TorchRL puts every transform in eval mode when it is attached; the normaliser (and
    # the reward scaler) learns only in training mode, so set the mode explicitly.
    env.train(bool(train))
    env.set_seed(int(seed))
    return env


def _find_transform(env: EnvBase, cls: type) -> Transform | None:
    while isinstance(env, TransformedEnv):
        transform = env.transform
        stack = list(transform) if isinstance(transform, Compose) else [transform]
        for t in stack:
            if isinstance(t, cls):
                return t
        env = env.base_env
    return None


def get_obs_norm(env: EnvBase) -> RunningObservationNorm | None:
    """The :class:`RunningObservationNorm` in ``env``'s transform stack, or ``None``."""
    return _find_transform(env, RunningObservationNorm)


def get_reward_scale(env: EnvBase) -> RunningRewardScale | None:
    """The :class:`~curiosity_rl.transforms.RunningRewardScale` in ``env``'s transform stack
    (``env.normalize_reward``), or ``None``."""
    return _find_transform(env, RunningRewardScale)


def make_eval_env(
    env_cfg: Any,
    seed: int,
    obs_norm_state_dict: Mapping[str, torch.Tensor] | None = None,
) -> TransformedEnv:
    """A separate single-copy env whose normaliser is loaded from a state dict and frozen.

    Its rewards are never scaled (``normalize_reward`` is forced off): evaluation returns
    are raw extrinsic returns.

    Args:
        env_cfg: as for :func:`make_env`; ``num_envs`` is forced to 1.
        seed: seed of the evaluation env (use one distinct from the training seed).
        obs_norm_state_dict: ``get_obs_norm(train_env).state_dict()``; required when
            ``normalize_obs`` is on unless you want the untrained (identity) statistics.

    Examples:
        >>> from curiosity_rl.training.config import EnvConfig
        >>> env = make_eval_env(EnvConfig(name="Hopper-v5"), seed=123, obs_norm_state_dict=None)
        >>> env.batch_size
        torch.Size([])
    """
    if dataclasses.is_dataclass(env_cfg) and not isinstance(env_cfg, type):
        off = {"normalize_reward": False} if "normalize_reward" in {f.name for f in dataclasses.fields(env_cfg)} else {}
        env_cfg = dataclasses.replace(env_cfg, num_envs=1, **off)
    else:
        env_cfg = {f: _get(env_cfg, f) for f in ("backend", "name", "normalize_obs", "max_episode_steps",
                                                 "vectorization", "action_repeat", "sparse_threshold")}
        env_cfg.update(num_envs=1, normalize_reward=False)
    env = make_env(env_cfg, seed, train=False)
    norm = get_obs_norm(env)
    if obs_norm_state_dict is not None:
        if norm is None:
            raise ValueError("obs_norm_state_dict given but normalize_obs is off for this env")
        norm.load_state_dict(dict(obs_norm_state_dict))
    env.eval()
    return env


def env_spec_dims(env: EnvBase) -> tuple[int, int]:
    """``(obs_dim, action_dim)`` of an env with a flat ``"observation"`` and ``"action"``."""
    batch_ndim = len(env.batch_size)
    obs_shape = env.observation_spec[OBS_KEY].shape[batch_ndim:]
    act_shape = env.action_spec.shape[batch_ndim:]
    return int(torch.Size(obs_shape).numel()), int(torch.Size(act_shape).numel())
