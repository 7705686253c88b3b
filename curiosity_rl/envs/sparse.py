"""Sparse forward-progress versions of the gymnasium MuJoCo locomotion tasks: ``Sparse<Task>-v5``.

VIME's SparseHalfCheetah (Houthooft et al., "VIME: Variational Information Maximizing
Exploration", NeurIPS 2016; ``envs/half_cheetah_env_x.py`` of its code) pays 1 for every step
on which the torso is past x = 5 and 0 otherwise. :class:`SparseForwardReward`
applies that rule to any gymnasium MuJoCo task whose ``qpos[0]`` is the torso's x (every
locomotion task: HalfCheetah, Hopper, Walker2d, Swimmer, Ant, Humanoid), and importing
:mod:`curiosity_rl.envs` registers ``Sparse<Task>-v5`` for each of them with gymnasium, so
``env.name=SparseHalfCheetah-v5`` selects one from a config and ``gymnasium.make`` builds it
on every path of :func:`~curiosity_rl.envs.make_env` (a single env, ``gym_sync``, ``serial``,
``env.action_repeat``).

What a ``Sparse<Task>-v5`` is:

* the dense ``<Task>-v5`` built with ``exclude_current_positions_from_observation=False``:
  the observation *includes the torso's position* (VIME's observation does; gymnasium v5
  drops it by default), so the reward is a function of the observed state. That adds x to a
  planar task's observation (HalfCheetah 17 -> 18, Hopper 11 -> 12, Walker2d 17 -> 18) and
  x and y to a 3-D one's (Ant, Humanoid, Swimmer). Every method sees the same observation;
* reward ``1`` while ``qpos[0] > threshold`` after the step, else ``0``: VIME's rule, with its
  HalfCheetah threshold 5 the default for every task
  (``gymnasium.make("SparseHopper-v5", threshold=2.0)`` sets another; from a config,
  ``env.sparse_threshold``). The return is the
  number of steps spent past the threshold;
  ``qpos[0]`` is the root joint's x, the torso frame's position (``observation[0]``); VIME reads
  the centre of mass of the torso's subtree, which stays within 0.2 m of it on HalfCheetah;
* the dense task's episode: gymnasium's limit of 1000 steps (``env.max_episode_steps``
  overrides it), and its own termination kept: HalfCheetah and Swimmer never terminate,
  Hopper, Walker2d, Ant and Humanoid end when unhealthy, as their dense versions do.

``info["dense_reward"]`` keeps the dense task's reward of the step and ``info["x_position"]``
the torso's x.
"""
from __future__ import annotations

import gymnasium
from gymnasium.envs.registration import load_env_creator

__all__ = ["SparseForwardReward", "make_sparse", "SPARSE_TASKS", "VIME_THRESHOLD", "register_sparse_tasks"]

#: VIME's SparseHalfCheetah threshold on the torso's x, in metres (episodes start near x = 0)
VIME_THRESHOLD = 5.0
#: the dense gymnasium tasks that get a ``Sparse`` version
SPARSE_TASKS = ("HalfCheetah-v5", "Hopper-v5", "Walker2d-v5", "Swimmer-v5", "Ant-v5", "Humanoid-v5")


class SparseForwardReward(gymnasium.Wrapper):
    """Replace the reward by 1 while the torso's x (``unwrapped.data.qpos[0]``) exceeds
    ``threshold`` after the step, else 0 (VIME's SparseHalfCheetah rule).

    Termination, truncation and the observation pass through unchanged; ``info`` gains
    ``"dense_reward"`` (the wrapped env's reward) and ``"x_position"``.

    Examples:
        >>> import numpy as np
        >>> env = SparseForwardReward(gymnasium.make("HalfCheetah-v5"), threshold=5.0)
        >>> _ = env.reset(seed=0)
        >>> qpos, qvel = env.unwrapped.data.qpos.copy(), env.unwrapped.data.qvel.copy()
        >>> qpos[0] = 6.0
        >>> env.unwrapped.set_state(qpos, qvel)
        >>> _, reward, terminated, truncated, info = env.step(np.zeros(6))
        >>> reward, terminated, truncated, info["x_position"] > 5.0
        (1.0, False, False, True)
    """

    def __init__(self, env: gymnasium.Env, threshold: float = VIME_THRESHOLD):
        super().__init__(env)
        self.threshold = float(threshold)

    def step(self, action):
        obs, dense_reward, terminated, truncated, info = self.env.step(action)
        x = float(self.env.unwrapped.data.qpos[0])
        info = {**info, "dense_reward": float(dense_reward), "x_position": x}
        return obs, 1.0 if x > self.threshold else 0.0, terminated, truncated, info


def make_sparse(dense_id: str, threshold: float = VIME_THRESHOLD, **kwargs) -> gymnasium.Env:
    """The entry point of ``Sparse<Task>-v5``: the unwrapped dense task ``dense_id`` with its torso
    position in the observation, in :class:`SparseForwardReward`. ``kwargs`` (``render_mode``,
    the task's own options) go to the dense task; ``gymnasium.make`` adds the time limit."""
    spec = gymnasium.spec(dense_id)
    creator = load_env_creator(spec.entry_point)
    env = creator(**{**spec.kwargs, **kwargs, "exclude_current_positions_from_observation": False})
    return SparseForwardReward(env, threshold)


def register_sparse_tasks() -> None:
    """Register ``Sparse<Task>-v5`` for every task of :data:`SPARSE_TASKS` (idempotent), with the
    dense task's episode limit."""
    for dense_id in SPARSE_TASKS:
        sparse_id = "Sparse" + dense_id
        if sparse_id not in gymnasium.envs.registry:
            gymnasium.register(sparse_id, entry_point=f"{__name__}:make_sparse", kwargs={"dense_id": dense_id},
                               max_episode_steps=gymnasium.spec(dense_id).max_episode_steps)


register_sparse_tasks()
