"""TorchRL environment builders for gymnasium (MuJoCo) and dm-control tasks.

:func:`make_env` returns a :class:`~torchrl.envs.TransformedEnv` whose observation is a
single float32 vector under ``"observation"``, optionally normalised by
:class:`~curiosity_rl.transforms.RunningObservationNorm`, with ``"step_count"`` (from
:class:`~torchrl.envs.StepCounter`) and ``"episode_reward"`` (from
:class:`~torchrl.envs.RewardSum`). The transform stack is::

    [dm-control only: Unsqueeze/Flatten of non-1-D entries, CatTensors(sorted keys)]
    DoubleToFloat -> ClipActionToSpec -> [RunningObservationNorm] -> NonFiniteGuard -> StepCounter -> RewardSum
        -> [RunningRewardScale]

``env.normalize_reward`` appends :class:`~curiosity_rl.transforms.RunningRewardScale`
(reward divided by the running std of the discounted return, Engstrom et al. 2020) after
``RewardSum``, so ``"episode_reward"`` stays the raw return; :func:`make_eval_env` never
scales.

:class:`~curiosity_rl.transforms.NonFiniteGuard` replaces NaN / inf in the observation and
the reward by 0 and flags them (``"observation_nonfinite"``, ``"reward_nonfinite"``).

Batched envs (``num_envs > 1``) carry the transforms on the *outer* env, so the
normaliser's statistics are shared by all copies. How the copies are stepped is chosen by
``env.vectorization``:

* ``"gym_sync"`` (the ``"auto"`` choice, for both backends): one in-process
  :class:`gymnasium.vector.SyncVectorEnv` wrapped by TorchRL's
  :class:`~torchrl.envs.GymWrapper`. Its auto-reset is *disabled*
  (``AutoresetMode.DISABLED``, the mode TorchRL's wrapper prefers): the collector resets
  the finished copies itself through ``reset_mask``, exactly as it does for a
  :class:`~torchrl.envs.SerialEnv`, so ``("next", "observation")`` is always the true
  last observation and no ``final_obs`` info has to be read and swapped at every step.
  One TensorDict per batched step instead of one per copy: collecting Hopper-v5 with
  our actor and 8 copies (``collector.engine: auto``) runs at 3,882 frames/s, 0.83 of the
  raw simulator's steps/s (TorchRL's collector on the same env and actor: 0.52).
  dm-control tasks join through :class:`~curiosity_rl.envs.dm_control.DMControlGymnasium`,
  a gymnasium adapter with the flat observation layout of the serial path (walker-walk with
  8 copies: collection at 0.84 of the raw simulator, TRPO end to end 2,298 frames/s).
  Figures: BENCHMARKS.md, "Throughput".
* ``"gym_async"``: the same copies in a :class:`gymnasium.vector.AsyncVectorEnv`, a worker
  process per copy, for hosts with cores to spare; the numbers of a run are the same as in
  process. On a 2-core host it collects Hopper-v5 at 0.52 of the raw simulator against 0.81
  in process (BENCHMARKS.md, "Where a collection batch goes").
* ``"serial"``: a :class:`~torchrl.envs.SerialEnv` of single envs.

``env.action_repeat = k > 1`` (the dm-control benchmarks' action repeat) wraps every
simulator copy in :class:`ActionRepeat`, a gymnasium wrapper that applies each policy
action for ``k`` simulator steps and sums their rewards, stopping early when the episode
ends inside the repeat (TorchRL's ``FrameSkipTransform`` cannot: it would step a finished
copy of a batched env). Those copies always go through the gymnasium path (dm-control
ones through ``DMControlGymnasium``, which has the serial path's flat layout).

``Sparse<Task>-v5`` (``SparseHalfCheetah-v5``, ``SparseHopper-v5``, ...) are the MuJoCo
locomotion tasks with VIME's sparse forward-progress reward (:mod:`~curiosity_rl.envs.sparse`):
registered with gymnasium when this package is imported, they take every path above.

Both seed copy ``i`` with the ``i``-th seed of TorchRL's seed chain, so for the same
seed and actions the two modes produce the same rollouts.

Action specs are left bounded as the task declares;
:class:`~curiosity_rl.transforms.action_clip.ClipActionToSpec` clips only the action
sent to the simulator.

Modules: :mod:`~curiosity_rl.envs.make` (:func:`make_env`, :func:`make_eval_env`,
:func:`get_obs_norm`, :func:`get_reward_scale`, :func:`env_spec_dims`), :mod:`~curiosity_rl.envs.base_env` (one
simulator copy), :mod:`~curiosity_rl.envs.vectorize` (``env.vectorization``),
:mod:`~curiosity_rl.envs.action_repeat` (:class:`ActionRepeat`),
:mod:`~curiosity_rl.envs.sparse` (:class:`SparseForwardReward`, the ``Sparse<Task>-v5`` ids),
:mod:`~curiosity_rl.envs.dm_control` (:func:`split_dmc_name`, the gymnasium adapter, the
flat observation layout). :class:`RunningObservationNorm` and :class:`RunningRewardScale`
live in :mod:`curiosity_rl.transforms` and are re-exported here (checkpoints and tests name
them so).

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
from curiosity_rl.envs.action_repeat import ActionRepeat
from curiosity_rl.envs.dm_control import split_dmc_name
from curiosity_rl.envs.make import OBS_KEY, env_spec_dims, get_obs_norm, get_reward_scale, make_env, make_eval_env
from curiosity_rl.envs.sparse import SPARSE_TASKS, SparseForwardReward
from curiosity_rl.envs.vectorize import VECTORIZATION_MODES
from curiosity_rl.transforms.observation_norm import RunningObservationNorm
from curiosity_rl.transforms.reward_scaling import RunningRewardScale

__all__ = [
    "ActionRepeat",
    "SparseForwardReward",
    "SPARSE_TASKS",
    "RunningObservationNorm",
    "RunningRewardScale",
    "make_env",
    "make_eval_env",
    "get_obs_norm",
    "get_reward_scale",
    "env_spec_dims",
    "split_dmc_name",
    "VECTORIZATION_MODES",
    "OBS_KEY",
]
