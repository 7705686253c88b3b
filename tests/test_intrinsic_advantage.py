"""The intrinsic value stream: non-episodic returns cross episode ends, extrinsic ones do not."""
import pytest
import torch
from tensordict import TensorDict
from torchrl.data import Bounded, Composite, Unbounded
from torchrl.objectives import ValueEstimators

from curiosity_rl.modules import make_gaussian_actor, make_value_network
from curiosity_rl.objectives import IntrinsicAdvantage, TRPOLoss

SPEC = Composite(observation=Unbounded(shape=(3,)))


def zero_critic(out_key="state_value"):
    critic = make_value_network(SPEC, hidden_sizes=(4,), out_key=out_key)
    with torch.no_grad():
        for p in critic.parameters():
            p.zero_()
    return critic


def batch_with_episode_end(T=10, end=4, reward_at=7):
    done = torch.zeros(T, 1, dtype=torch.bool)
    done[end] = True
    reward = torch.zeros(T, 1)
    reward[reward_at] = 1.0
    td = TensorDict(observation=torch.randn(T, 3), batch_size=[T])
    td["next"] = TensorDict(observation=torch.randn(T, 3), reward=reward.clone(), intrinsic_reward=reward.clone(),
                            done=done, terminated=done.clone(), batch_size=[T])
    return td


@pytest.mark.parametrize("episodic", [False, True])
def test_intrinsic_advantage_crosses_episode_end_only_when_non_episodic(episodic):
    gamma, lmbda = 0.9, 0.8
    td = batch_with_episode_end()
    loss = TRPOLoss(make_gaussian_actor(SPEC, Bounded(-1.0, 1.0, shape=(1,))), zero_critic())
    loss.make_value_estimator(ValueEstimators.GAE, gamma=gamma, lmbda=lmbda)
    loss.value_estimator(td)
    extrinsic = td["advantage"].clone()
    assert torch.equal(extrinsic[:5], torch.zeros(5, 1))  # the episode end cuts the extrinsic return
    stream = IntrinsicAdvantage(zero_critic("intrinsic_state_value"), beta=0.5, gamma=gamma, lmbda=lmbda,
                                episodic=episodic)
    stream(td)
    intrinsic = td["intrinsic_advantage"]
    # with V = 0, Â_int[t] = (γλ)^(7-t) for t <= 7 when the return runs on
    expected = torch.tensor([(gamma * lmbda) ** (7 - t) if t <= 7 else 0.0 for t in range(10)]).unsqueeze(-1)
    if episodic:
        expected[:5] = 0.0
    assert torch.allclose(intrinsic, expected, atol=1e-6)
    assert torch.allclose(td["advantage"], extrinsic + 0.5 * intrinsic)
    assert ("next", "_intrinsic_never_done") not in td.keys(True)


def test_intrinsic_critic_loss_reaches_only_the_intrinsic_critic():
    td = batch_with_episode_end()
    td["advantage"] = torch.zeros(10, 1)
    critic = make_value_network(SPEC, hidden_sizes=(4,), out_key="intrinsic_state_value")
    stream = IntrinsicAdvantage(critic)
    stream(td)
    stream.loss_critic(td).backward()
    assert all(p.grad is not None for p in critic.parameters())


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="beta"):
        IntrinsicAdvantage(zero_critic("v"), beta=-1)
    with pytest.raises(ValueError, match="gamma"):
        IntrinsicAdvantage(zero_critic("v"), gamma=0.0)
