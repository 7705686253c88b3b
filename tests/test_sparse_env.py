"""The sparse forward-progress tasks (curiosity_rl.envs.sparse): VIME's SparseHalfCheetah rule on
gymnasium MuJoCo locomotion tasks, through gymnasium, make_env and the shipped configs."""
from __future__ import annotations

import dataclasses
import os
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium
import numpy as np
import pytest
import torch

from curiosity_rl.envs import SPARSE_TASKS, SparseForwardReward, env_spec_dims, make_env
from curiosity_rl.envs.sparse import VIME_THRESHOLD
from curiosity_rl.training.config import EnvConfig, load_config

SPARSE_CONFIGS = Path(__file__).resolve().parents[1] / "configs" / "sparse"


def _place(env: gymnasium.Env, x: float, z: float | None = None) -> None:
    """Put the torso at ``x`` (and height ``z``), at rest."""
    data = env.unwrapped.data
    qpos, qvel = data.qpos.copy(), np.zeros_like(data.qvel)
    qpos[0] = x
    if z is not None:
        qpos[1] = z
    env.unwrapped.set_state(qpos, qvel)


def _step_at(env: gymnasium.Env, x: float, z: float | None = None):
    _place(env, x, z)
    return env.step(np.zeros(env.action_space.shape))


@pytest.mark.parametrize("task", ["HalfCheetah-v5", "Hopper-v5"])
def test_reward_is_zero_below_the_threshold_and_one_above(task):
    env = gymnasium.make("Sparse" + task)
    env.reset(seed=0)
    for x, expected in ((VIME_THRESHOLD - 0.5, 0.0), (VIME_THRESHOLD + 0.5, 1.0), (-3.0, 0.0), (20.0, 1.0)):
        obs, reward, terminated, truncated, info = _step_at(env, x)
        assert reward == expected, x
        assert info["x_position"] == pytest.approx(x, abs=0.05) and obs[0] == pytest.approx(info["x_position"])
        assert np.isfinite(info["dense_reward"]) and not terminated and not truncated
    env.close()


def test_the_threshold_is_a_parameter():
    env = gymnasium.make("SparseHalfCheetah-v5", threshold=1.0)
    env.reset(seed=0)
    assert _step_at(env, 1.5)[1] == 1.0 and _step_at(env, 0.5)[1] == 0.0
    wrapped = SparseForwardReward(gymnasium.make("HalfCheetah-v5"), threshold=-1.0)
    wrapped.reset(seed=0)
    assert _step_at(wrapped, 0.0)[1] == 1.0


def test_observation_includes_the_torso_x_and_the_episode_is_the_dense_tasks():
    for task in SPARSE_TASKS:
        dense, sparse = gymnasium.spec(task), gymnasium.spec("Sparse" + task)
        assert sparse.max_episode_steps == dense.max_episode_steps == 1000
    for task, extra in (("HalfCheetah-v5", 1), ("Hopper-v5", 1), ("Walker2d-v5", 1), ("Ant-v5", 2)):
        dense, sparse = gymnasium.make(task), gymnasium.make("Sparse" + task)
        assert sparse.observation_space.shape[0] == dense.observation_space.shape[0] + extra, task
        obs, _ = sparse.reset(seed=0)
        assert obs[0] == sparse.unwrapped.data.qpos[0]
        dense.close(), sparse.close()


def test_truncation_is_kept():
    env = gymnasium.make("SparseHalfCheetah-v5", max_episode_steps=3)
    env.reset(seed=0)
    flags = [env.step(env.action_space.sample())[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]
    env.close()


def test_hopper_termination_passes_through():
    env = gymnasium.make("SparseHopper-v5")
    # a torso below Hopper's healthy height (0.7) ends the episode, past the threshold or not
    for x, expected in ((VIME_THRESHOLD + 1.0, 1.0), (0.0, 0.0)):
        env.reset(seed=0)
        _, reward, terminated, truncated, _ = _step_at(env, x, z=0.3)
        assert terminated and not truncated and reward == expected
    env.reset(seed=0)
    assert not _step_at(env, 0.0)[2]  # standing at the start: healthy
    env.close()


@pytest.mark.parametrize("vectorization", ["gym_sync", "serial"])
def test_make_env_builds_the_sparse_task_on_both_paths(vectorization):
    cfg = EnvConfig(name="SparseHalfCheetah-v5", num_envs=2, vectorization=vectorization, max_episode_steps=5)
    env = make_env(cfg, seed=0)
    assert env.batch_size == torch.Size([2]) and env_spec_dims(env) == (18, 6)
    td = env.rollout(7, break_when_any_done=False)
    assert td["next", "reward"].shape == (2, 7, 1) and set(td["next", "reward"].unique().tolist()) <= {0.0, 1.0}
    assert td["next", "truncated"][:, 4].all()  # max_episode_steps ends the episode
    env.close()


def test_make_env_pays_the_copy_past_the_threshold():
    env = make_env(EnvConfig(name="SparseHalfCheetah-v5", num_envs=2, vectorization="gym_sync",
                             normalize_obs=False), seed=0)
    td = env.reset()
    copies = env.base_env._env.envs  # the SyncVectorEnv's gymnasium copies
    _place(copies[1], VIME_THRESHOLD + 1.0)
    td["action"] = torch.zeros(2, 6)
    out = env.step(td)
    assert out["next", "reward"].squeeze(-1).tolist() == [0.0, 1.0]
    assert out["next", "observation"][1, 0].item() == pytest.approx(VIME_THRESHOLD + 1.0, abs=0.05)
    env.close()


def test_action_repeat_sums_the_sparse_rewards():
    env = make_env(EnvConfig(name="SparseHalfCheetah-v5", action_repeat=4, normalize_obs=False), seed=0)
    td = env.reset()
    _place(env.base_env._env, VIME_THRESHOLD + 1.0)
    td["action"] = torch.zeros(6)
    assert env.step(td)["next", "reward"].item() == 4.0  # four simulator steps past the threshold
    env.close()


@pytest.mark.parametrize("name, algorithm", [("trpo_cheetah", "trpo"), ("trpo_rnd_cheetah", "trpo_exp"),
                                             ("dual_cheetah", "dual_trpo")])
def test_sparse_cheetah_configs_are_the_cartpole_ones_with_the_task_swapped(name, algorithm):
    cfg = load_config(str(SPARSE_CONFIGS / f"{name}.yaml"), [])
    assert cfg.algorithm == algorithm and cfg.env.backend == "gym" and cfg.env.name == "SparseHalfCheetah-v5"
    cartpole = load_config(str(SPARSE_CONFIGS / f"{name.replace('cheetah', 'cartpole')}.yaml"), [])
    assert dataclasses.replace(cfg, env=cartpole.env, output_dir=cartpole.output_dir) == cartpole


def _first_reward(env, x: float, place) -> float:
    td = env.reset()
    place(env, x)
    td["action"] = torch.zeros(env.action_spec.shape)
    return env.step(td)["next", "reward"].reshape(-1)[-1].item()


@pytest.mark.parametrize("path", ["single", "gym_sync", "action_repeat", "eval"])
def test_sparse_threshold_reaches_every_env_path(path):
    from curiosity_rl.envs import make_eval_env

    cfg = EnvConfig(name="SparseHalfCheetah-v5", normalize_obs=False, sparse_threshold=10.0,
                    num_envs=2 if path == "gym_sync" else 1, vectorization="gym_sync",
                    action_repeat=2 if path == "action_repeat" else 1)
    env = make_eval_env(cfg, seed=0, obs_norm_state_dict=None) if path == "eval" else make_env(cfg, seed=0)

    def place(e, x):
        base = e.base_env._env
        _place(base.envs[-1] if path == "gym_sync" else base, x)

    per_step = 2.0 if path == "action_repeat" else 1.0
    assert _first_reward(env, 6.0, place) == 0.0  # past VIME's 5, not past 10
    assert _first_reward(env, 11.0, place) == per_step
    env.close()


def test_sparse_threshold_is_refused_on_other_tasks_and_must_be_positive():
    from curiosity_rl.errors import ConfigError

    with pytest.raises(ConfigError, match=r"^env.sparse_threshold: only a Sparse<Task>-v5 task .*'Hopper-v5'"):
        load_config(str(SPARSE_CONFIGS.parent / "base.yaml"), ["env.sparse_threshold=10"])
    with pytest.raises(ConfigError, match=r"^env.sparse_threshold: must be > 0"):
        load_config(str(SPARSE_CONFIGS / "trpo_cheetah.yaml"), ["env.sparse_threshold=-1"])
    assert load_config(str(SPARSE_CONFIGS / "trpo_cheetah.yaml"), ["env.sparse_threshold=20"]).env.sparse_threshold == 20
