"""Tests of curiosity_rl.envs on real gymnasium (MuJoCo) and dm-control tasks."""
from __future__ import annotations

import dataclasses
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest
import torch
from tensordict import TensorDict
from torchrl.collectors import Collector
from torchrl.envs import GymWrapper, SerialEnv
from torchrl.envs.utils import check_env_specs

from curiosity_rl.envs import (
    RunningObservationNorm,
    env_spec_dims,
    get_obs_norm,
    make_env,
    make_eval_env,
)
from curiosity_rl.training.config import EnvConfig

HOPPER = EnvConfig(backend="gym", name="Hopper-v5")
WALKER = EnvConfig(backend="dmc", name="walker-walk")


def _rollout(env, steps, seed=0):
    torch.manual_seed(seed)  # env.rollout without a policy uses env.rand_action (torch RNG)
    return env.rollout(steps, break_when_any_done=False)


@pytest.mark.parametrize("cfg, obs_dim, act_dim", [(HOPPER, 11, 3), (WALKER, 24, 6)], ids=["hopper", "walker"])
def test_build_specs_and_keys(cfg, obs_dim, act_dim):
    env = make_env(cfg, seed=0)
    check_env_specs(env)
    assert env.batch_size == torch.Size([])
    assert env_spec_dims(env) == (obs_dim, act_dim)
    td = _rollout(env, 20)
    obs = td["next", "observation"]
    assert obs.dtype == torch.float32 and obs.shape == (20, obs_dim)
    assert td["observation"].dtype == torch.float32
    assert td["action"].dtype == torch.float32
    assert td["next", "episode_reward"].shape == (20, 1)
    assert td["next", "step_count"].shape == (20, 1)
    # step_count counts (reset to 1 after each end of episode)
    steps = td["next", "step_count"][:, 0]
    assert steps[0] == 1 and (steps[1:] <= steps[:-1] + 1).all()
    # episode_reward is the running sum of rewards within an episode
    first_done = int(td["next", "done"][:, 0].nonzero()[0]) if td["next", "done"].any() else 19
    torch.testing.assert_close(td["next", "episode_reward"][first_done],
                               td["next", "reward"][: first_done + 1].sum(0))
    assert env.action_spec.space.low.min() >= -1 and env.action_spec.space.high.max() <= 1
    assert isinstance(get_obs_norm(env), RunningObservationNorm)
    env.close()


@pytest.mark.parametrize("vectorization, base_cls", [("serial", SerialEnv), ("gym_sync", GymWrapper)])
def test_batched_env_shares_stats(vectorization, base_cls):
    env = make_env(EnvConfig(name="Hopper-v5", num_envs=2, vectorization=vectorization), seed=0)
    assert isinstance(env.base_env, base_cls)
    assert env.batch_size == torch.Size([2])
    check_env_specs(env)
    norm = get_obs_norm(env)
    count0 = norm.stats.count.item()
    td = _rollout(env, 30)
    assert td.shape == (2, 30) and td["next", "observation"].shape == (2, 30, 11)
    assert td["next", "episode_reward"].shape == (2, 30, 1)
    n_resets = int(td["next", "done"][:, :-1].sum())  # the last step is not followed by a reset
    # one shared normaliser: every step of both copies, plus the initial and partial resets
    assert norm.stats.count.item() - count0 == pytest.approx(2 * 30 + 2 + n_resets, abs=1e-2)
    # the two copies are seeded differently
    assert not torch.equal(td["observation"][0, 0], td["observation"][1, 0])
    env.close()


def test_dmc_batched_and_step_limit():
    env = make_env(EnvConfig(backend="dmc", name="walker-walk", num_envs=2, max_episode_steps=5), seed=1)
    td = _rollout(env, 12)
    assert td["next", "observation"].shape == (2, 12, 24)
    truncated = td["next", "truncated"][0, :, 0]
    assert truncated.nonzero().flatten().tolist() == [4, 9]
    env.close()


def test_gym_max_episode_steps_above_default_limit_is_counted():
    env = make_env(EnvConfig(name="Hopper-v5", max_episode_steps=3), seed=0)
    td = _rollout(env, 7)
    assert td["next", "step_count"][:, 0].max() <= 3
    env.close()


@pytest.mark.parametrize("cfg", [HOPPER, WALKER, EnvConfig(name="Hopper-v5", num_envs=2),
                                 EnvConfig(name="Hopper-v5", num_envs=2, vectorization="serial")],
                         ids=["hopper", "walker", "hopper_x2_gym_sync", "hopper_x2_serial"])
def test_same_seed_same_rollout(cfg):
    a, b, c = make_env(cfg, seed=3), make_env(cfg, seed=3), make_env(cfg, seed=4)
    ta, tb, tc = _rollout(a, 40), _rollout(b, 40), _rollout(c, 40)
    for key in (("next", "observation"), ("next", "reward"), "action", ("next", "done")):
        assert torch.equal(ta[key], tb[key]), key
    assert not torch.equal(ta["next", "observation"], tc["next", "observation"])
    torch.testing.assert_close(get_obs_norm(a).state_dict(), get_obs_norm(b).state_dict())
    for env in (a, b, c):
        env.close()


def test_normaliser_freezes_in_eval_and_state_dict_round_trips():
    env = make_env(HOPPER, seed=0)
    norm = get_obs_norm(env)
    assert norm.training
    _rollout(env, 50)
    trained = {k: v.clone() for k, v in norm.state_dict().items()}
    assert set(trained) == {"stats.mean", "stats.var", "stats.count"}
    assert trained["stats.count"] > 50

    env.eval()
    td = _rollout(env, 20)
    for k, v in norm.state_dict().items():
        assert torch.equal(v, trained[k]), k
    assert td["next", "observation"].abs().max() <= 10.0

    env.train()
    _rollout(env, 5)
    assert norm.stats.count > trained["stats.count"]

    fresh = RunningObservationNorm((11,))
    fresh.load_state_dict(trained)
    for k, v in fresh.state_dict().items():
        assert torch.equal(v, trained[k]), k
    # also through the env's own state_dict
    other = make_env(HOPPER, seed=1)
    other.load_state_dict(env.state_dict())
    torch.testing.assert_close(get_obs_norm(other).state_dict(), norm.state_dict())
    env.close()
    other.close()


def test_apply_transform_on_a_batch_without_update():
    norm = RunningObservationNorm((3,))
    norm.train()
    norm.stats.update(torch.tensor([[1.0, 2.0, 3.0], [3.0, 6.0, 9.0]]))
    count = norm.stats.count.clone()
    batch = TensorDict(observation=torch.tensor([[2.0, 4.0, 6.0]] * 4 + [[1e6, 0.0, 0.0]]), batch_size=[5])
    out = norm(batch)["observation"]
    assert out.shape == (5, 3)
    assert out[:4].abs().max() < 1e-3
    assert out[4, 0] == 10.0  # clipped
    assert torch.equal(norm.stats.count, count)  # forward never updates
    raw = torch.randn(7, 2, 3)
    torch.testing.assert_close(norm._apply_transform(raw), ((raw - norm.stats.mean) / norm.stats.std).clamp(-10, 10))


def test_normalised_observation_uses_stats():
    env = make_env(HOPPER, seed=0)
    env.eval()
    norm = get_obs_norm(env)
    norm.stats.mean.fill_(1.0)
    norm.stats.var.fill_(4.0)
    raw_env = make_env(EnvConfig(name="Hopper-v5", normalize_obs=False), seed=0)
    assert get_obs_norm(raw_env) is None
    normed, raw = _rollout(env, 10), _rollout(raw_env, 10)
    torch.testing.assert_close(normed["next", "observation"], ((raw["next", "observation"] - 1.0) / 2.0).clamp(-10, 10))
    env.close()
    raw_env.close()


def test_make_eval_env_uses_given_statistics():
    train_env = make_env(EnvConfig(name="Hopper-v5", num_envs=2), seed=0)
    _rollout(train_env, 40)
    state = {k: v.clone() for k, v in get_obs_norm(train_env).state_dict().items()}

    eval_env = make_eval_env(EnvConfig(name="Hopper-v5", num_envs=2), seed=100, obs_norm_state_dict=state)
    assert eval_env.batch_size == torch.Size([])
    eval_norm = get_obs_norm(eval_env)
    assert not eval_norm.training
    for k, v in eval_norm.state_dict().items():
        assert torch.equal(v, state[k]), k
    td = _rollout(eval_env, 30)
    for k, v in eval_norm.state_dict().items():  # frozen while evaluating
        assert torch.equal(v, state[k]), k
    # the eval env's observations are the raw ones normalised by the given statistics
    raw_env = make_env(EnvConfig(name="Hopper-v5", normalize_obs=False), seed=100)
    raw = _rollout(raw_env, 30)
    expected = ((raw["next", "observation"] - state["stats.mean"]) / state["stats.var"].sqrt()).clamp(-10, 10)
    torch.testing.assert_close(td["next", "observation"], expected)
    # training the train env further does not touch the eval env
    _rollout(train_env, 5)
    assert torch.equal(eval_norm.stats.count, state["stats.count"])

    with pytest.raises(ValueError):
        make_eval_env(EnvConfig(name="Hopper-v5", normalize_obs=False), seed=0, obs_norm_state_dict=state)
    for env in (train_env, eval_env, raw_env):
        env.close()


# --------------------------------------------------------------------------- gym_sync mode
def test_vectorization_choice():
    assert isinstance(make_env(EnvConfig(name="Hopper-v5", num_envs=2), seed=0).base_env, GymWrapper)
    assert isinstance(make_env(EnvConfig(name="Hopper-v5", num_envs=2, vectorization="serial"), seed=0).base_env,
                      SerialEnv)
    dmc = make_env(EnvConfig(backend="dmc", name="walker-walk", num_envs=2), seed=0)  # auto -> gym_sync too
    assert isinstance(dmc.base_env, GymWrapper)
    assert isinstance(make_env(EnvConfig(backend="dmc", name="walker-walk", num_envs=2, vectorization="serial"),
                               seed=0).base_env, SerialEnv)
    # a single copy is never vectorised (batch size [])
    assert make_env(EnvConfig(name="Hopper-v5", vectorization="gym_sync"), seed=0).batch_size == torch.Size([])
    with pytest.raises(ValueError, match="vectorization"):
        make_env({"backend": "gym", "name": "Hopper-v5", "num_envs": 2, "vectorization": "async"}, seed=0)


def test_gym_sync_specs():
    env = make_env(EnvConfig(name="Hopper-v5", num_envs=4, vectorization="gym_sync"), seed=0)
    check_env_specs(env)
    assert env.batch_size == torch.Size([4]) and env_spec_dims(env) == (11, 3)
    assert set(env.observation_spec.keys()) == {"observation", "step_count", "episode_reward",
                                                 "observation_nonfinite", "reward_nonfinite"}  # NonFiniteGuard flags
    env.close()


def test_gym_sync_equals_serial_over_episode_boundaries():
    """Same seed + same actions -> bit-identical rollouts (copies seeded by the same chain)."""
    cfg = dict(name="Hopper-v5", num_envs=3, max_episode_steps=15)
    a = make_env(EnvConfig(vectorization="gym_sync", **cfg), seed=5)
    b = make_env(EnvConfig(vectorization="serial", **cfg), seed=5)
    ta, tb = _rollout(a, 120), _rollout(b, 120)
    assert ta["next", "done"].sum() >= 6  # several ends (terminations and truncations at 15)
    assert ta["next", "truncated"].any()
    for key in tb.keys(True, True):
        assert torch.equal(ta[key], tb[key]), key
    torch.testing.assert_close(get_obs_norm(a).state_dict(), get_obs_norm(b).state_dict())
    a.close()
    b.close()


def test_gym_sync_collector_auto_reset():
    """Ends of episodes inside a collector batch: done set on the last step, then a fresh start."""
    n, steps = 4, 100
    env = make_env(EnvConfig(name="Hopper-v5", num_envs=n, vectorization="gym_sync", normalize_obs=False,
                             max_episode_steps=25), seed=0)
    torch.manual_seed(0)
    collector = Collector(env, None, frames_per_batch=n * steps, total_frames=n * steps)
    batch = next(iter(collector))
    collector.shutdown()
    assert batch.shape == (n, steps)
    done = batch["next", "done"][..., 0]
    terminated, truncated = batch["next", "terminated"][..., 0], batch["next", "truncated"][..., 0]
    assert torch.equal(done, terminated | truncated)
    assert terminated.any() and truncated.any()
    obs, next_obs = batch["observation"], batch["next", "observation"]
    count, ret, rew = batch["next", "step_count"][..., 0], batch["next", "episode_reward"][..., 0], batch["next", "reward"][..., 0]
    for i in range(n):
        start = 0
        for t in range(steps):
            # the episode's running step count and return, reset per copy
            assert count[i, t] == t - start + 1
            torch.testing.assert_close(ret[i, t], rew[i, start:t + 1].sum(), rtol=1e-5, atol=1e-4)
            if t + 1 == steps:
                break
            if done[i, t]:
                # the stored next observation is the true last one, not the reset one:
                # Hopper terminates when unhealthy (height <= 0.7 or |angle| >= 0.2)
                if terminated[i, t]:
                    z, angle = next_obs[i, t, 0], next_obs[i, t, 1]
                    assert z <= 0.7 or angle.abs() >= 0.2 or next_obs[i, t].abs().max() >= 100
                if truncated[i, t]:
                    assert count[i, t] == 25
                # the next step starts from a fresh (healthy, near-initial) state
                assert not torch.equal(obs[i, t + 1], next_obs[i, t])
                assert obs[i, t + 1, 0] > 1.2 and obs[i, t + 1, 1].abs() < 0.01
                start = t + 1
            else:
                assert torch.equal(obs[i, t + 1], next_obs[i, t])
    env.close()


def test_gym_sync_collector_reproducible():
    def collect(seed):
        env = make_env(EnvConfig(name="Hopper-v5", num_envs=4, vectorization="gym_sync"), seed=seed)
        torch.manual_seed(0)
        collector = Collector(env, None, frames_per_batch=256, total_frames=512)
        batches = [b.clone() for b in collector]
        collector.shutdown()
        env.close()
        return batches

    a, b, c = collect(1), collect(1), collect(2)
    for ba, bb in zip(a, b, strict=True):
        for key in (("next", "observation"), ("next", "reward"), "action", ("next", "done"),
                    ("next", "episode_reward")):
            assert torch.equal(ba[key], bb[key]), key
    assert not torch.equal(a[0]["next", "observation"], c[0]["next", "observation"])


def test_dmc_gym_sync_equals_serial_across_episode_ends():
    """dm-control copies in one gymnasium SyncVectorEnv give the SerialEnv path's numbers:
    same flat observation layout, seeding, rewards and episode ends (a 20-step limit here)."""
    rollouts = {}
    for mode in ("serial", "gym_sync"):
        env = make_env(EnvConfig(backend="dmc", name="cartpole-swingup_sparse", num_envs=2, vectorization=mode,
                                 normalize_obs=False, max_episode_steps=20), seed=3)
        check_env_specs(env)
        torch.manual_seed(0)
        rollouts[mode] = env.rollout(50, break_when_any_done=False)
    a, b = rollouts["serial"], rollouts["gym_sync"]
    assert a["next", "done"].sum() == 4  # both copies ended twice
    for key in (("next", "observation"), ("next", "reward"), ("next", "done"), ("next", "episode_reward"), "action"):
        assert torch.equal(a[key], b[key]), key


def test_action_repeat_sums_rewards_of_the_repeated_simulator_steps():
    """One step of ActionRepeat(env, 3) = three steps of the same env with the same action,
    rewards summed; the repeat stops at the episode's end (time limit 10, 3 does not divide it)."""
    import gymnasium
    import numpy as np

    from curiosity_rl.envs import ActionRepeat

    plain = gymnasium.make("Hopper-v5", max_episode_steps=10)
    repeated = ActionRepeat(gymnasium.make("Hopper-v5", max_episode_steps=10), repeat=3)
    obs_a, _ = plain.reset(seed=5)
    obs_b, _ = repeated.reset(seed=5)
    np.testing.assert_array_equal(obs_a, obs_b)
    rng = np.random.default_rng(0)
    for call in range(4):  # 3 + 3 + 3 + 1 simulator steps
        action = rng.uniform(-1, 1, size=3)
        total, steps = 0.0, 0
        for _ in range(3):
            obs_a, r, term_a, trunc_a, _ = plain.step(action)
            total, steps = total + r, steps + 1
            if term_a or trunc_a:
                break
        obs_b, r_b, term_b, trunc_b, _ = repeated.step(action)
        np.testing.assert_array_equal(obs_a, obs_b)
        assert r_b == pytest.approx(total, abs=1e-12)
        assert (term_b, trunc_b) == (term_a, trunc_a)
        if term_a or trunc_a:
            break
    assert call == 3 and steps == 1 and trunc_b  # the 10th simulator step ended it, inside the last repeat
    with pytest.raises(ValueError, match="action repeat"):
        ActionRepeat(plain, repeat=0)


@pytest.mark.parametrize("num_envs, vectorization", [(1, "auto"), (2, "gym_sync"), (2, "serial")])
def test_dmc_action_repeat_ends_episodes_after_limit_over_repeat_policy_steps(num_envs, vectorization):
    """dm-control cartpole (1000 simulator steps) with action_repeat 4 ends after 250 policy
    steps, in every vectorization, with the flat observation layout of the plain env."""
    cfg = EnvConfig(backend="dmc", name="cartpole-swingup_sparse", num_envs=num_envs,
                    vectorization=vectorization, normalize_obs=False, action_repeat=4)
    env = make_env(cfg, seed=1)
    plain = make_env(EnvConfig(backend="dmc", name="cartpole-swingup_sparse", num_envs=num_envs,
                               vectorization=vectorization, normalize_obs=False), seed=1)
    assert torch.equal(env.reset()["observation"], plain.reset()["observation"])  # same seeding and layout
    check_env_specs(env)
    td = _rollout(env, 260)
    done = td["next", "done"].reshape(-1, 260) if num_envs > 1 else td["next", "done"].reshape(1, 260)
    for copy in done:
        assert copy.squeeze(-1).nonzero().flatten().tolist()[:1] == [249]
    assert td["next", "step_count"].max() == 250
    reward = td["next", "reward"]
    assert reward.min() >= 0 and reward.max() <= 4  # a sum of 4 sparse rewards in [0, 1]


@pytest.mark.parametrize("cfg, policy_steps", [
    (EnvConfig(backend="dmc", name="cartpole-swingup_sparse", max_episode_steps=20, action_repeat=4), 5),
    (EnvConfig(backend="gym", name="Hopper-v5", max_episode_steps=10, action_repeat=3), 4),
], ids=["dmc", "gym"])
def test_max_episode_steps_counts_simulator_steps_under_action_repeat(cfg, policy_steps):
    """A limit of T simulator steps ends the episode after ceil(T / k) policy steps."""
    env = make_env(dataclasses.replace(cfg, normalize_obs=False), seed=0)
    td = _rollout(env, 3 * policy_steps)
    steps = td["next", "step_count"].squeeze(-1)
    truncated = td["next", "truncated"].squeeze(-1)
    assert steps.max() == policy_steps  # no episode runs past the limit
    assert truncated.any() and (steps[truncated] == policy_steps).all()  # and the limit is what ends them
    if cfg.backend == "dmc":  # cartpole never terminates: every episode is exactly the limit
        assert td["next", "done"].squeeze(-1).nonzero().flatten().tolist()[:2] == [policy_steps - 1, 2 * policy_steps - 1]
