"""TorchRL environment builders for gymnasium (MuJoCo) and dm-control tasks.

:func:`make_env` returns a :class:`~torchrl.envs.TransformedEnv` whose observation is a
single float32 vector under ``"observation"``, optionally normalised by
:class:`RunningObservationNorm`, with ``"step_count"`` (from
:class:`~torchrl.envs.StepCounter`) and ``"episode_reward"`` (from
:class:`~torchrl.envs.RewardSum`). The transform stack is::

    [dm-control only: Unsqueeze/Flatten of non-1-D entries, CatTensors(sorted keys)]
    DoubleToFloat -> ClipActionToSpec -> [RunningObservationNorm] -> StepCounter -> RewardSum

Batched envs (``num_envs > 1``) carry the transforms on the *outer* env, so the
normaliser's statistics are shared by all copies. How the copies are stepped is chosen by
``env.vectorization``:

* ``"gym_sync"`` (the ``"auto"`` choice): one in-process
  :class:`gymnasium.vector.SyncVectorEnv` wrapped by TorchRL's
  :class:`~torchrl.envs.GymWrapper`. Its auto-reset is *disabled*
  (``AutoresetMode.DISABLED``, the mode TorchRL's wrapper prefers): the collector resets
  the finished copies itself through ``reset_mask``, exactly as it does for a
  :class:`~torchrl.envs.SerialEnv`, so ``("next", "observation")`` is always the true
  last observation and no ``final_obs`` info has to be read and swapped at every step.
  One TensorDict per batched step instead of one per copy: collecting Hopper-v5 with
  our actor and 8 copies ran at ~3,600 frames/s against ~2,500 for a ``SerialEnv``.
  dm-control tasks join through ``_DMControlGymnasium``, a gymnasium adapter with the
  flat observation layout of the serial path (walker-walk TRPO end to end: 2,880 frames/s
  with 8 copies against 844 for one ``DMControlEnv``).
* ``"serial"``: a :class:`~torchrl.envs.SerialEnv` of single envs.

``env.action_repeat = k > 1`` (the dm-control benchmarks' action repeat) wraps every
simulator copy in :class:`ActionRepeat`, a gymnasium wrapper that applies each policy
action for ``k`` simulator steps and sums their rewards, stopping early when the episode
ends inside the repeat (TorchRL's ``FrameSkipTransform`` cannot: it would step a finished
copy of a batched env). Those copies always go through the gymnasium path (dm-control
ones through ``_DMControlGymnasium``, which has the serial path's flat layout).

Both seed copy ``i`` with the ``i``-th seed of TorchRL's seed chain, so for the same
seed and actions the two modes produce the same rollouts.

Action specs are left bounded as the task declares;
:class:`~curiosity_rl.transforms.action_clip.ClipActionToSpec` clips only the action
sent to the simulator.

Examples:
    >>> from curiosity_rl.training.config import EnvConfig
    >>> env = make_env(EnvConfig(name="Hopper-v5"), seed=0)
    >>> td = env.rollout(5)
    >>> td["next", "observation"].shape, td["next", "observation"].dtype
    (torch.Size([5, 11]), torch.float32)
    >>> env_spec_dims(env)
    (11, 3)
    >>> norm = get_obs_norm(env)
    >>> eval_env = make_eval_env(EnvConfig(name="Hopper-v5"), seed=1, obs_norm_state_dict=norm.state_dict())
    >>> get_obs_norm(eval_env).training
    False
"""
from __future__ import annotations

import dataclasses
import functools
import inspect
from collections.abc import Mapping
from typing import Any

import numpy as np
import torch
from torchrl._utils import seed_generator
from torchrl.envs import (
    CatTensors,
    Compose,
    DMControlEnv,
    DoubleToFloat,
    EnvBase,
    FlattenObservation,
    GymEnv,
    GymWrapper,
    RewardSum,
    SerialEnv,
    StepCounter,
    Transform,
    TransformedEnv,
    UnsqueezeTransform,
)

from curiosity_rl.transforms.action_clip import ClipActionToSpec
from curiosity_rl.transforms.observation_norm import RunningObservationNorm

__all__ = [
    "ActionRepeat",
    "RunningObservationNorm",
    "make_env",
    "make_eval_env",
    "get_obs_norm",
    "env_spec_dims",
]

OBS_KEY = "observation"


# --------------------------------------------------------------------------- builders
class ActionRepeat:
    """Gymnasium wrapper: each ``step(action)`` runs ``repeat`` simulator steps with ``action``.

    The returned reward is the sum of the ``repeat`` rewards, the observation and info are the
    last step's, and the repeat stops at the first step that terminates or truncates the
    episode (so a time limit of ``T`` simulator steps still ends the episode at step ``T``).
    With ``repeat = 1`` it is the identity. Built lazily (a ``gymnasium.Wrapper`` subclass) so
    that importing this module does not import gymnasium.

    Examples:
        >>> import gymnasium
        >>> env = ActionRepeat(gymnasium.make("Pendulum-v1"), repeat=4)  # a 200-step time limit
        >>> _ = env.reset(seed=0)
        >>> truncated = [env.step(env.action_space.sample())[3] for _ in range(50)]
        >>> truncated.index(True) + 1  # 50 policy steps = 200 simulator steps
        50
    """

    def __new__(cls, env, repeat: int):
        import gymnasium

        if int(repeat) < 1:
            raise ValueError(f"action repeat must be >= 1, got {repeat}")

        class _ActionRepeat(gymnasium.Wrapper):
            def __init__(self, env, repeat: int):
                super().__init__(env)
                self.repeat = int(repeat)

            def step(self, action):
                total = 0.0
                for _ in range(self.repeat):
                    obs, reward, terminated, truncated, info = self.env.step(action)
                    total += float(reward)
                    if terminated or truncated:
                        break
                return obs, total, terminated, truncated, info

        return _ActionRepeat(env, repeat)


def _get(cfg: Any, name: str, default: Any = None) -> Any:
    if isinstance(cfg, Mapping):
        return cfg.get(name, default)
    return getattr(cfg, name, default)


def _split_dmc(name: str) -> tuple[str, str]:
    domain, sep, task = name.partition("-")
    if not sep or not domain or not task:
        raise ValueError(f"dm-control env names are 'domain-task' (e.g. 'walker-walk'), got {name!r}")
    return domain, task


def _dmc_accepts_time_limit(domain: str, task: str) -> bool:
    from dm_control import suite

    try:
        fn = suite._DOMAINS[domain].SUITE[task]
        return "time_limit" in inspect.signature(fn).parameters
    except (KeyError, TypeError, ValueError):
        return False


def _make_base_env(backend: str, name: str, max_episode_steps: int | None, action_repeat: int = 1) -> EnvBase:
    """One un-transformed env (module-level so that ``functools.partial`` of it pickles)."""
    if action_repeat > 1:  # the gymnasium path, where ActionRepeat can stop at an episode end
        return GymWrapper(_gymnasium_copy(backend, name, max_episode_steps, action_repeat)())
    if backend == "gym":
        kwargs = {} if max_episode_steps is None else {"max_episode_steps": int(max_episode_steps)}
        return GymEnv(name, **kwargs)
    if backend == "dmc":
        domain, task = _split_dmc(name)
        kwargs = {}
        if max_episode_steps is not None and _dmc_accepts_time_limit(domain, task):
            # The StepCounter enforces the limit; lift the suite's own (1000 steps) so a
            # longer limit works too.
            kwargs["time_limit"] = float("inf")
        return DMControlEnv(domain, task, **kwargs)
    raise ValueError(f"unknown env backend {backend!r} (expected 'gym' or 'dmc')")


VECTORIZATION_MODES = ("auto", "serial", "gym_sync")


def _resolve_vectorization(backend: str, vectorization: str | None) -> str:
    """``"serial"`` or ``"gym_sync"`` for ``(backend, env.vectorization)``."""
    mode = "auto" if vectorization is None else str(vectorization)
    if mode not in VECTORIZATION_MODES:
        raise ValueError(f"unknown env vectorization {mode!r} (expected one of {', '.join(VECTORIZATION_MODES)})")
    if mode == "auto":
        return "gym_sync"
    return mode


class _SyncVectorGymWrapper(GymWrapper):
    """:class:`~torchrl.envs.GymWrapper` of a gymnasium ``SyncVectorEnv`` seeded like a ``SerialEnv``.

    ``set_seed(s)`` seeds copy ``i`` with the ``i``-th element of TorchRL's seed chain
    ``s, g(s), g(g(s)), ...`` (what :class:`~torchrl.envs.SerialEnv` of single
    :class:`~torchrl.envs.GymEnv` does) instead of gymnasium's ``s, s+1, ...``, so that
    runs with neighbouring seeds do not share copies and the two modes are interchangeable.
    """

    def _set_seed(self, seed: int | None) -> None:
        if seed is None:
            return
        seeds, s = [], int(seed)
        for _ in range(int(self.batch_size[0])):
            seeds.append(s)
            s = seed_generator(s)
        self._env.reset(seed=seeds)

    def set_seed(self, seed: int | None = None, static_seed: bool = False) -> int | None:
        self._set_seed(seed)
        if seed is None or static_seed:
            return seed
        for _ in range(int(self.batch_size[0])):
            seed = seed_generator(seed)
        return seed  # the next seed of the chain, as SerialEnv.set_seed returns


class _DMControlGymnasium:
    """A dm-control suite task as a gymnasium env with one flat float64 observation.

    The observation is the task's entries flattened and concatenated in sorted-key order,
    the layout :func:`_dmc_flatten_transforms` gives the :class:`~torchrl.envs.DMControlEnv`
    path, so that gymnasium's in-process ``SyncVectorEnv`` can batch dm-control tasks too.
    ``reset(seed=s)`` reseeds the task's random state as ``DMControlEnv.set_seed(s)`` does.
    An episode is *terminated* when dm-control ends it with discount 0 and *truncated* when
    it ends on the suite's time limit.
    """

    def __new__(cls, *args, **kwargs):  # a gymnasium.Env subclass built lazily (import cost)
        import gymnasium

        class _Env(gymnasium.Env):
            metadata = {"render_modes": []}

            def __init__(self, domain: str, task: str, lift_time_limit: bool):
                from dm_control import suite

                task_kwargs = {"time_limit": float("inf")} if lift_time_limit else {}
                self.dm_env = suite.load(domain, task, task_kwargs=task_kwargs)
                self._keys = sorted(self.dm_env.observation_spec())
                dim = sum(int(np.prod(self.dm_env.observation_spec()[k].shape)) for k in self._keys)
                self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (dim,), np.float64)
                act = self.dm_env.action_spec()
                self.action_space = gymnasium.spaces.Box(act.minimum.astype(np.float64),
                                                         act.maximum.astype(np.float64), act.shape, np.float64)

            def _flat(self, observation) -> np.ndarray:
                return np.concatenate([np.asarray(observation[k], np.float64).ravel() for k in self._keys])

            def reset(self, *, seed=None, options=None):
                if seed is not None:
                    self.dm_env.task._random = np.random.RandomState(seed)
                return self._flat(self.dm_env.reset().observation), {}

            def step(self, action):
                ts = self.dm_env.step(action)
                terminated = bool(ts.last() and ts.discount == 0)
                return self._flat(ts.observation), float(ts.reward or 0.0), terminated, bool(ts.last()) and not terminated, {}

        return _Env(*args, **kwargs)


def _repeated(make_one, action_repeat: int):
    """``make_one()``, wrapped in :class:`ActionRepeat` when ``action_repeat > 1`` (with 1 the
    wrapper would only add a Python call to every simulator step)."""
    env = make_one()
    return env if action_repeat == 1 else ActionRepeat(env, action_repeat)


def _gymnasium_copy(backend: str, name: str, max_episode_steps: int | None, action_repeat: int):
    """A picklable factory of one gymnasium copy of the task, wrapped in :class:`ActionRepeat`.

    gymnasium ids are ``gymnasium.make(name[, max_episode_steps=...])``, the env that
    :class:`~torchrl.envs.GymEnv` builds (its ``TimeLimit`` counts simulator steps, inside the
    repeat). dm-control tasks go through ``_DMControlGymnasium``; a ``max_episode_steps`` lifts
    the suite's own limit (the ``StepCounter`` enforces it, as on the serial path).
    """
    if backend == "gym":
        import gymnasium

        kwargs = {} if max_episode_steps is None else {"max_episode_steps": int(max_episode_steps)}
        make_one = functools.partial(gymnasium.make, name, **kwargs)
    elif backend == "dmc":
        domain, task = _split_dmc(name)
        lift = max_episode_steps is not None and _dmc_accepts_time_limit(domain, task)
        make_one = functools.partial(_DMControlGymnasium, domain, task, lift)
    else:
        raise ValueError(f"unknown env backend {backend!r} (expected 'gym' or 'dmc')")
    return functools.partial(_repeated, make_one, int(action_repeat))


def _sync_vector(make_one, num_envs: int) -> EnvBase:
    import gymnasium

    vec = gymnasium.vector.SyncVectorEnv(
        [make_one] * num_envs, autoreset_mode=gymnasium.vector.AutoresetMode.DISABLED
    )
    return _SyncVectorGymWrapper(vec)


def _dmc_flatten_transforms(base: EnvBase) -> list[Transform]:
    """Make every dm-control observation entry 1-D, then concatenate them (sorted keys)."""
    batch_ndim = len(base.batch_size)
    spec = base.observation_spec
    keys = sorted(k for k in spec.keys(True, True) if isinstance(k, str) or len(k) == 1)
    keys = [k if isinstance(k, str) else k[0] for k in keys]
    transforms: list[Transform] = []
    scalars = [k for k in keys if spec[k].ndim - batch_ndim == 0]
    if scalars:
        transforms.append(UnsqueezeTransform(dim=-1, in_keys=scalars, out_keys=scalars))
    for k in keys:
        nd = spec[k].ndim - batch_ndim
        if nd > 1:
            transforms.append(FlattenObservation(first_dim=-nd, last_dim=-1, in_keys=[k], out_keys=[k]))
    transforms.append(CatTensors(in_keys=keys, out_key=OBS_KEY, del_keys=True))
    return transforms


def make_env(env_cfg: Any, seed: int, *, train: bool = True) -> TransformedEnv:
    """Build, seed and return the (possibly batched) training or evaluation env.

    Args:
        env_cfg: an :class:`~curiosity_rl.training.config.EnvConfig` (or any object /
            mapping with ``backend``, ``name``, ``num_envs``, ``normalize_obs``,
            ``max_episode_steps`` and optionally ``vectorization``: ``"auto"`` (default),
            ``"serial"`` or ``"gym_sync"``; see the module docstring).
        seed: seed of the env (``env.set_seed(seed)``; copy ``i`` of a batched env gets
            the ``i``-th seed of TorchRL's seed chain, in both vectorization modes). Rollouts are reproducible for a
            given seed (and torch RNG state of the policy) on one machine.
        train: when ``False`` the observation normaliser is created in eval mode (frozen).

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
    max_steps = _get(env_cfg, "max_episode_steps", None)
    if num_envs < 1:
        raise ValueError(f"num_envs must be >= 1, got {num_envs}")

    action_repeat = int(_get(env_cfg, "action_repeat", 1))
    if action_repeat < 1:
        raise ValueError(f"action_repeat must be >= 1, got {action_repeat}")
    mode = _resolve_vectorization(backend, _get(env_cfg, "vectorization", "auto"))
    # every copy built from gymnasium (flat dm-control observations) or through TorchRL's own
    # GymEnv / DMControlEnv (dm-control entries flattened below)
    gymnasium_path = action_repeat > 1 or (num_envs > 1 and mode == "gym_sync")

    factory = functools.partial(_make_base_env, backend, name, max_steps, action_repeat)
    if num_envs == 1:
        base = factory()
    elif mode == "gym_sync":
        # Measured on this machine (1 core of real parallelism), Hopper-v5 random actions:
        # gymnasium sync vector env in GymWrapper, 8 copies: 3,387 frames/s with SAME_STEP
        # auto-reset, ~4,500 with auto-reset disabled; SerialEnv(8) 1,204; GymEnv(num_envs=8)
        # (subprocesses) 2,343; raw gymnasium single env ~7,900 steps/s.
        # Auto-reset is disabled: TorchRL resets finished copies (``_reset`` mask ->
        # ``reset(options={"reset_mask": ...})``), and a copy stepped after its end without
        # a reset makes gymnasium raise instead of silently continuing.
        base = _sync_vector(_gymnasium_copy(backend, name, max_steps, action_repeat), num_envs)
    else:
        # SerialEnv rather than GymEnv(name, num_envs=n): GymEnv's vectorised form is a
        # gymnasium AsyncVectorEnv (spawned worker processes, ~3 s start-up per env, and a
        # `if __name__ == "__main__"` guard needed in scripts). Measured on this 2-core
        # machine, random-action rollouts of Hopper-v5 (500 steps after warm-up):
        #   num_envs=2: GymEnv 1149 frames/s vs SerialEnv 2464 frames/s
        #   num_envs=4: GymEnv 1742 frames/s vs SerialEnv 2610 frames/s
        # (single GymEnv: 2963 frames/s). SerialEnv also works for dm-control.
        base = SerialEnv(num_envs, factory)

    transforms: list[Transform] = []
    if backend == "dmc" and not gymnasium_path:  # the gymnasium path is flat already
        transforms += _dmc_flatten_transforms(base)
    transforms.append(DoubleToFloat())
    # the policy samples unbounded Gaussian actions; only the copy sent to the simulator
    # is clipped to the action bounds, the batch keeps the sampled action
    transforms.append(ClipActionToSpec())
    env = TransformedEnv(base, Compose(*transforms))
    if normalize_obs:
        obs_spec = env.observation_spec[OBS_KEY]
        shape = obs_spec.shape[len(env.batch_size):]
        env.append_transform(RunningObservationNorm(shape))
    # max_episode_steps counts simulator steps: ceil(T / k) policy steps (gymnasium's own
    # TimeLimit, inside the repeat, ends the same step; the dm-control path relies on this one)
    env.append_transform(StepCounter(max_steps=None if max_steps is None else -(-int(max_steps) // action_repeat)))
    env.append_transform(RewardSum(in_keys=["reward"], out_keys=["episode_reward"]))
    # TorchRL puts every transform in eval mode when it is attached; the normaliser
    # learns only in training mode, so set the mode explicitly.
    env.train(bool(train))
    env.set_seed(int(seed))
    return env


def get_obs_norm(env: EnvBase) -> RunningObservationNorm | None:
    """The :class:`RunningObservationNorm` in ``env``'s transform stack, or ``None``."""
    while isinstance(env, TransformedEnv):
        transform = env.transform
        stack = list(transform) if isinstance(transform, Compose) else [transform]
        for t in stack:
            if isinstance(t, RunningObservationNorm):
                return t
        env = env.base_env
    return None


def make_eval_env(
    env_cfg: Any,
    seed: int,
    obs_norm_state_dict: Mapping[str, torch.Tensor] | None = None,
) -> TransformedEnv:
    """A separate single-copy env whose normaliser is loaded from a state dict and frozen.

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
        env_cfg = dataclasses.replace(env_cfg, num_envs=1)
    else:
        env_cfg = {f: _get(env_cfg, f) for f in ("backend", "name", "normalize_obs", "max_episode_steps",
                                                 "vectorization", "action_repeat")}
        env_cfg["num_envs"] = 1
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
