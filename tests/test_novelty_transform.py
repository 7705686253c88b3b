"""NoveltyRewardTransform inside real Hopper envs and on collected batches."""
from __future__ import annotations

import copy
import os
import warnings

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest
import torch
from tensordict import TensorDict
from torch import nn
from torchrl.envs import Compose, DoubleToFloat, GymEnv, SerialEnv, TransformedEnv
from torchrl.envs.utils import check_env_specs
from torchrl.objectives.value import GAE

from curiosity_rl.modules.novelty import AutoencoderNovelty, RNDNovelty
from curiosity_rl.transforms import NoveltyRewardTransform

OBS_DIM = 11
NORMALIZATIONS = ["none", "reward_std", "return_std"]


def _hopper():
    return TransformedEnv(GymEnv("Hopper-v5"), DoubleToFloat())


def _make_env(transform: NoveltyRewardTransform, num_envs: int | None = None) -> TransformedEnv:
    if num_envs is None:
        env = TransformedEnv(GymEnv("Hopper-v5"), Compose(DoubleToFloat(), transform))
    else:
        env = TransformedEnv(SerialEnv(num_envs, _hopper), transform)
    # TorchRL attaches transforms in eval() mode; collection updates the statistics.
    return env.train()


def _model(seed: int = 0) -> RNDNovelty:
    torch.manual_seed(seed)
    model = RNDNovelty(OBS_DIM)
    # realistic observation statistics, so that the rewards are not all alike
    model.update_obs_stats(torch.randn(256, OBS_DIM) * 0.5)
    return model


class FirstFeature(nn.Module):
    """A novelty "model" whose novelty is the first observation feature: lets a test
    feed an exact, known stream of intrinsic rewards through the transform."""

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return obs[..., :1]


def _stream_batch(rewards: torch.Tensor, done: torch.Tensor | None = None) -> TensorDict:
    """A [*envs, T] batch whose raw intrinsic rewards (via FirstFeature) are ``rewards``."""
    shape = rewards.shape
    if done is None:
        done = torch.zeros(*shape, 1, dtype=torch.bool)
    return TensorDict(
        {
            "next": {
                "observation": rewards.unsqueeze(-1).expand(*shape, 3).clone(),
                "reward": torch.zeros(*shape, 1),
                "done": done,
            }
        },
        batch_size=shape,
    )


def _discounted_returns(rewards: torch.Tensor, gamma: float) -> torch.Tensor:
    returns = torch.empty_like(rewards)
    running = torch.zeros(rewards.shape[:-1])
    for t in range(rewards.shape[-1]):
        running = gamma * running + rewards[..., t]
        returns[..., t] = running
    return returns


@pytest.mark.parametrize("normalization", NORMALIZATIONS)
@pytest.mark.parametrize("num_envs", [None, 2])
def test_env_and_batch_modes_agree(normalization, num_envs):
    model = _model()
    transform = NoveltyRewardTransform(
        model, normalization=normalization, total_reward_key="total_reward", beta=0.5
    )
    initial_state = copy.deepcopy(transform.state_dict())
    env = _make_env(transform, num_envs)
    env.set_seed(0)
    rollout = env.rollout(80, break_when_any_done=False)
    assert rollout["next", "done"].any()  # the filter must cross episode ends
    expected_shape = (80, 1) if num_envs is None else (num_envs, 80, 1)
    assert rollout["next", "intrinsic_reward"].shape == expected_shape
    assert rollout["next", "total_reward"].shape == rollout["next", "reward"].shape

    offline = NoveltyRewardTransform(
        model, normalization=normalization, total_reward_key="total_reward", beta=0.5
    )
    offline.load_state_dict(initial_state)
    batch = rollout.exclude(("next", "intrinsic_reward"), ("next", "total_reward"))
    offline(batch)
    for key in ["intrinsic_reward", "total_reward"]:
        torch.testing.assert_close(batch["next", key], rollout["next", key], atol=1e-5, rtol=1e-5)
    for key, value in transform.state_dict().items():
        torch.testing.assert_close(offline.state_dict()[key], value, atol=1e-5, rtol=1e-5)
    if normalization == "return_std":
        torch.testing.assert_close(offline.running_return, transform.running_return, atol=1e-5, rtol=1e-5)
    else:
        assert transform.running_return is None


def test_batched_envs_give_per_env_rewards():
    model = _model()
    env = _make_env(NoveltyRewardTransform(model), num_envs=2)
    env.set_seed(0)
    rollout = env.rollout(30, break_when_any_done=False)
    intrinsic = rollout["next", "intrinsic_reward"]
    assert intrinsic.shape == (2, 30, 1)
    with torch.no_grad():
        expected = model(rollout["next", "observation"])
    torch.testing.assert_close(intrinsic, expected)
    assert not torch.allclose(intrinsic[0], intrinsic[1])


@pytest.mark.parametrize("normalization", NORMALIZATIONS)
@pytest.mark.parametrize("num_envs", [None, 2])
def test_check_env_specs(normalization, num_envs):
    transform = NoveltyRewardTransform(
        AutoencoderNovelty(OBS_DIM), normalization=normalization, total_reward_key="total_reward"
    )
    env = _make_env(transform, num_envs)
    check_env_specs(env)
    assert set(env.full_reward_spec.keys()) == {"reward", "intrinsic_reward", "total_reward"}
    spec = env.full_reward_spec["intrinsic_reward"]
    assert spec.shape == env.full_reward_spec["reward"].shape
    assert spec.dtype == env.full_reward_spec["reward"].dtype


def test_extrinsic_reward_is_untouched():
    actions_env = TransformedEnv(GymEnv("Hopper-v5"), DoubleToFloat())
    env = _make_env(NoveltyRewardTransform(_model(), total_reward_key="total_reward", beta=2.0))
    env.set_seed(0)
    rollout = env.rollout(40, break_when_any_done=False)

    # Replay the same actions in a plain env: the rewards must be the same.
    actions_env.set_seed(0)
    td = actions_env.reset()
    plain_rewards = []
    for action in rollout["action"]:
        td["action"] = action
        td = actions_env.step(td)
        plain_rewards.append(td["next", "reward"])
        td = actions_env.step_mdp(td) if not td["next", "done"].any() else actions_env.reset()
    torch.testing.assert_close(rollout["next", "reward"], torch.stack(plain_rewards))
    torch.testing.assert_close(
        rollout["next", "total_reward"],
        rollout["next", "reward"] + 2.0 * rollout["next", "intrinsic_reward"],
    )

    # Batch mode does not touch it either.
    batch = rollout.clone()
    reward = batch["next", "reward"].clone()
    NoveltyRewardTransform(_model(), normalization="return_std", total_reward_key="total_reward")(batch)
    assert torch.equal(batch["next", "reward"], reward)


def test_return_filter_is_per_env_and_resets_only_the_env_that_ended():
    gamma, steps = 0.9, 10
    rewards = torch.rand(2, steps, generator=torch.Generator().manual_seed(0))
    done = torch.zeros(2, steps, 1, dtype=torch.bool)
    done[0, 3] = True  # env 0 ends its episode mid-batch, env 1 does not

    episodic = NoveltyRewardTransform(FirstFeature(), normalization="return_std", gamma=gamma)
    episodic(_stream_batch(rewards, done))
    # env 0 restarted after step 3, env 1 carried on as if nothing happened
    expected_0 = _discounted_returns(rewards[0, 4:], gamma)[-1]
    expected_1 = _discounted_returns(rewards[1], gamma)[-1]
    torch.testing.assert_close(episodic.running_return, torch.stack([expected_0, expected_1]))

    # the same batch without the done: env 1's filter is identical
    no_done = NoveltyRewardTransform(FirstFeature(), normalization="return_std", gamma=gamma)
    no_done(_stream_batch(rewards))
    assert torch.equal(no_done.running_return[1], episodic.running_return[1])
    assert not torch.allclose(no_done.running_return[0], episodic.running_return[0])

    # Burda et al.'s non-episodic filter ignores the done, still per env
    burda = NoveltyRewardTransform(
        FirstFeature(), normalization="return_std", gamma=gamma, episodic_return_filter=False
    )
    burda(_stream_batch(rewards, done))
    torch.testing.assert_close(burda.running_return, no_done.running_return)

    # consecutive batches continue the filter (as consecutive collector batches do)
    split = NoveltyRewardTransform(FirstFeature(), normalization="return_std", gamma=gamma)
    split(_stream_batch(rewards[:, :5], done[:, :5]))
    second = _stream_batch(rewards[:, 5:], done[:, 5:])
    split(second)
    torch.testing.assert_close(split.running_return, episodic.running_return)
    torch.testing.assert_close(split.state_dict()["return_stats.var"], episodic.state_dict()["return_stats.var"])
    split.reset_return_filter()
    assert split.running_return is None


def test_env_partial_reset_resets_only_that_env():
    transform = NoveltyRewardTransform(_model(), normalization="return_std")
    env = _make_env(transform, num_envs=2)
    env.set_seed(0)
    env.rollout(5)
    before = transform.running_return.clone()
    assert (before > 0).all()
    env.reset(TensorDict({"_reset": torch.tensor([[True], [False]])}, batch_size=[2]))
    assert transform.running_return[0] == 0
    assert transform.running_return[1] == before[1]

    burda = NoveltyRewardTransform(_model(), normalization="return_std", episodic_return_filter=False)
    env = _make_env(burda, num_envs=2)
    env.set_seed(0)
    env.rollout(5)
    before = burda.running_return.clone()
    env.reset()
    assert torch.equal(burda.running_return, before)


@pytest.mark.parametrize("normalization", ["reward_std", "return_std"])
def test_state_dict_round_trip(normalization):
    transform = NoveltyRewardTransform(_model(0), normalization=normalization)
    env = _make_env(transform)
    env.set_seed(0)
    rollout = env.rollout(50, break_when_any_done=False)
    state = transform.state_dict()
    stats_key = f"{normalization.split('_')[0]}_stats"
    assert {f"{stats_key}.mean", f"{stats_key}.var", f"{stats_key}.count"} <= set(state)
    assert any(key.startswith("model.") for key in state)
    assert state[f"{stats_key}.count"] > 40

    restored = NoveltyRewardTransform(_model(1), normalization=normalization)
    restored.load_state_dict(state)
    for key, value in state.items():
        assert torch.equal(restored.state_dict()[key], value), key
    transform.eval()
    restored.eval()
    a = transform(rollout.clone())["next", "intrinsic_reward"]
    b = restored(rollout.clone())["next", "intrinsic_reward"]
    assert torch.equal(a, b)


@pytest.mark.parametrize("normalization", ["reward_std", "return_std"])
def test_eval_freezes_statistics(normalization):
    model = _model()
    transform = NoveltyRewardTransform(model, normalization=normalization)
    env = _make_env(transform, num_envs=2)
    env.set_seed(0)
    env.rollout(20)
    frozen = copy.deepcopy(transform.state_dict())
    running = transform.running_return

    env.eval()
    assert model.training  # the model's mode belongs to its trainer
    rollout = env.rollout(20, break_when_any_done=False)
    transform(rollout.clone())
    for key, value in transform.state_dict().items():
        assert torch.equal(value, frozen[key]), key
    if running is not None:
        # steps no longer advance the filter; the rollout's reset still restarted it
        assert (running != 0).any()
        assert torch.equal(transform.running_return, torch.zeros_like(running))
    std = frozen[f"{normalization.split('_')[0]}_stats.var"].sqrt()
    with torch.no_grad():
        raw = model(rollout["next", "observation"])
    torch.testing.assert_close(rollout["next", "intrinsic_reward"], raw / std)

    env.train()
    env.rollout(5)
    assert not torch.equal(transform.state_dict()[f"{normalization.split('_')[0]}_stats.count"],
                           frozen[f"{normalization.split('_')[0]}_stats.count"])


def test_eval_with_untouched_statistics_warns():
    transform = NoveltyRewardTransform(FirstFeature(), normalization="reward_std").eval()
    with pytest.warns(UserWarning, match="env.train"):
        transform(_stream_batch(torch.rand(1, 4)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        transform(_stream_batch(torch.rand(1, 4)))  # warns once only


@pytest.mark.parametrize(("gamma", "offset"), [(0.9, 0.0), (0.99, -0.05)])
def test_return_std_normalises_intrinsic_returns_to_unit_std(gamma, offset):
    # iid rewards from 16 envs. With gamma=0.99 they are centred: for non-negative
    # rewards the return's mean ramps up for ~1/(1-gamma) steps after the filter
    # starts, and that warm-up would dominate the variance of a short stream.
    rewards = 0.1 * torch.rand(16, 3000, generator=torch.Generator().manual_seed(0)) + offset
    raw_returns = _discounted_returns(rewards, gamma)
    assert raw_returns[:, 1500:].std() < 0.3  # far from 1 before normalisation

    transform = NoveltyRewardTransform(FirstFeature(), normalization="return_std", gamma=gamma)
    normalised = transform(_stream_batch(rewards))["next", "intrinsic_reward"].squeeze(-1)
    returns = _discounted_returns(normalised, gamma)
    assert abs(returns[:, 1500:].std().item() - 1.0) < 0.15
    # the rewards themselves are not unit-std: that would be the other normaliser
    assert normalised[:, 1500:].std() < 0.5


def test_reward_std_normalises_intrinsic_rewards_to_unit_std():
    rewards = 0.05 * torch.rand(4, 4000, generator=torch.Generator().manual_seed(0)) + 0.2
    assert rewards.std() < 0.05
    transform = NoveltyRewardTransform(FirstFeature(), normalization="reward_std")
    normalised = transform(_stream_batch(rewards))["next", "intrinsic_reward"].squeeze(-1)
    assert abs(normalised[:, 2000:].std().item() - 1.0) < 0.1
    # only divided, not centred (report sec. 5.1.3): the mean/std ratio is kept
    ratio = normalised[:, 2000:].mean() / normalised[:, 2000:].std()
    torch.testing.assert_close(ratio, rewards[:, 2000:].mean() / rewards[:, 2000:].std(), rtol=0.05, atol=0)


def test_time_dimension_is_the_last_batch_dimension():
    rewards = torch.rand(2, 6)
    transform = NoveltyRewardTransform(FirstFeature(), normalization="return_std", gamma=0.5)
    batch = _stream_batch(rewards)
    batch.names = [None, "time"]
    transform(batch)
    torch.testing.assert_close(transform.running_return, _discounted_returns(rewards, 0.5)[:, -1])

    wrong = _stream_batch(rewards)
    wrong.names = ["time", None]
    with pytest.raises(ValueError, match="last batch dimension"):
        transform(wrong)
    with pytest.raises(ValueError, match="time dimension"):
        transform(_stream_batch(rewards)[0, 0])


def test_total_reward_trains_an_unmodified_torchrl_estimator():
    env = _make_env(NoveltyRewardTransform(_model(), total_reward_key="total_reward", beta=0.3))
    env.set_seed(0)
    rollout = env.rollout(20, break_when_any_done=False)
    from tensordict.nn import TensorDictModule

    value = TensorDictModule(nn.Linear(OBS_DIM, 1), in_keys=["observation"], out_keys=["state_value"])
    gae = GAE(gamma=0.99, lmbda=0.95, value_network=value)
    gae.set_keys(reward="total_reward")
    with_total = gae(rollout.clone())["advantage"]
    gae.set_keys(reward="reward")
    with_reward = gae(rollout.clone())["advantage"]
    assert not torch.allclose(with_total, with_reward)


def test_bad_arguments_raise():
    model = RNDNovelty(OBS_DIM)
    with pytest.raises(ValueError, match="Unknown normalization"):
        NoveltyRewardTransform(model, normalization="batch_std")
    with pytest.raises(ValueError, match="gamma"):
        NoveltyRewardTransform(model, normalization="return_std", gamma=1.5)
    with pytest.raises(ValueError, match="beta"):
        NoveltyRewardTransform(model, beta=-1.0)
    with pytest.raises(ValueError, match="one observation key"):
        NoveltyRewardTransform(model, in_keys=["observation", "pixels"])
    with pytest.raises(TypeError, match="nn.Module"):
        NoveltyRewardTransform(lambda obs: obs)
    wrong_dim = NoveltyRewardTransform(RNDNovelty(OBS_DIM + 1))
    with pytest.raises(ValueError, match=r"\[\.\.\., 12\]"):
        wrong_dim(TensorDict({"next": {"observation": torch.randn(5, OBS_DIM)}}, [5]))
    with pytest.raises(KeyError, match="reward key"):
        TransformedEnv(_hopper(), NoveltyRewardTransform(model, reward_key="score")).full_reward_spec
