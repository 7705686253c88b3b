"""One un-transformed simulator copy of a task: the base env under :func:`~curiosity_rl.envs.make_env`'s transforms.

:func:`make_base_env` is TorchRL's own :class:`~torchrl.envs.GymEnv` or
:class:`~torchrl.envs.DMControlEnv`, or, with an action repeat, a
:class:`~torchrl.envs.GymWrapper` of :func:`gymnasium_copy`, the gymnasium form of the task
that the ``gym_sync`` vectorisation batches too.
"""
from __future__ import annotations

import functools

import gymnasium
from torchrl.envs import DMControlEnv, EnvBase, GymEnv, GymWrapper

from curiosity_rl.envs.action_repeat import repeated
from curiosity_rl.envs.dm_control import DMControlGymnasium, dmc_accepts_time_limit, split_dmc_name

__all__ = ["make_base_env", "gymnasium_copy"]


def make_base_env(backend: str, name: str, max_episode_steps: int | None, action_repeat: int = 1,
                  task_kwargs: dict | None = None) -> EnvBase:
    """One un-transformed env (module-level so that ``functools.partial`` of it pickles).
    ``task_kwargs`` go to ``gymnasium.make`` (e.g. a ``Sparse<Task>-v5``'s ``threshold``)."""
    if action_repeat > 1:  # the gymnasium path, where ActionRepeat can stop at an episode end
        return GymWrapper(gymnasium_copy(backend, name, max_episode_steps, action_repeat, task_kwargs)())
    if backend == "gym":
        kwargs = {} if max_episode_steps is None else {"max_episode_steps": int(max_episode_steps)}
        return GymEnv(name, **kwargs, **(task_kwargs or {}))
    if backend == "dmc":
        domain, task = split_dmc_name(name)
        kwargs = {}
        if max_episode_steps is not None and dmc_accepts_time_limit(domain, task):
            # The StepCounter enforces the limit; lift the suite's own (1000 steps) so a
            # longer limit works too.
            kwargs["time_limit"] = float("inf")
        return DMControlEnv(domain, task, **kwargs)
    raise ValueError(f"unknown env backend {backend!r} (expected 'gym' or 'dmc')")


def gymnasium_copy(backend: str, name: str, max_episode_steps: int | None, action_repeat: int,
                   task_kwargs: dict | None = None):
    """A picklable factory of one gymnasium copy of the task, wrapped in :class:`~curiosity_rl.envs.ActionRepeat`.

    gymnasium ids (``Sparse<Task>-v5`` included: :mod:`~curiosity_rl.envs.sparse` registers them)
    are ``gymnasium.make(name[, max_episode_steps=...])``, the env that
    :class:`~torchrl.envs.GymEnv` builds (its ``TimeLimit`` counts simulator steps, inside the
    repeat). dm-control tasks go through :class:`~curiosity_rl.envs.dm_control.DMControlGymnasium`;
    a ``max_episode_steps`` lifts the suite's own limit (the ``StepCounter`` enforces it, as on
    the serial path). ``task_kwargs`` (gymnasium ids only) go to ``gymnasium.make``.
    """
    if backend == "gym":
        kwargs = {} if max_episode_steps is None else {"max_episode_steps": int(max_episode_steps)}
        make_one = functools.partial(gymnasium.make, name, **kwargs, **(task_kwargs or {}))
    elif task_kwargs:
        raise ValueError(f"task options {sorted(task_kwargs)} are for gymnasium ids only, not the {backend!r} backend")
    elif backend == "dmc":
        domain, task = split_dmc_name(name)
        lift = max_episode_steps is not None and dmc_accepts_time_limit(domain, task)
        make_one = functools.partial(DMControlGymnasium, domain, task, lift)
    else:
        raise ValueError(f"unknown env backend {backend!r} (expected 'gym' or 'dmc')")
    return functools.partial(repeated, make_one, int(action_repeat))
