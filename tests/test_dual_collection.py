"""Mixed collection (π acts on some copies) and the adaptive bonus weight (issue 16)."""
import pytest
import torch
from tensordict import TensorDict

from curiosity_rl.modules import MixedCollectionPolicy
from curiosity_rl.objectives.adaptive_bonus import AdaptiveBonusWeight
from test_dual_trpo_loss import ACT_DIM, OBS_DIM, make_dual, perturb


def mixed_batch(loss, num_envs=4, steps=6, num_target=1, seed=0):
    policy = MixedCollectionPolicy(loss.behavior_actor, loss.target_actor, num_target)
    g = torch.Generator().manual_seed(seed)
    rows = []
    with torch.no_grad():
        for _ in range(steps):
            obs = torch.randn(num_envs, OBS_DIM, generator=g, dtype=torch.float64)
            rows.append(policy(TensorDict(observation=obs, batch_size=[num_envs])))
    return torch.stack(rows, dim=1)  # [envs, T], as a collector lays it out


def test_the_batch_records_which_policy_acted_and_its_log_prob():
    loss = make_dual()
    perturb(loss.target_actor, seed=2, scale=0.3)
    batch = mixed_batch(loss, num_target=1)
    flag = batch["collected_by_target"].squeeze(-1)
    assert flag[0].all() and not flag[1:].any()
    pi = loss.target_loss.get_dist(batch)
    mu = loss.behavior_loss.get_dist(batch)
    log_pi, log_mu = pi.log_prob(batch["action"]), mu.log_prob(batch["action"])
    # the stored log-probability is the acting policy's on every row
    torch.testing.assert_close(batch["action_log_prob"][flag], log_pi[flag])
    torch.testing.assert_close(batch["action_log_prob"][~flag], log_mu[~flag])
    # so the target's ratio is exactly 1 on its own steps and π/μ elsewhere
    ratio = loss.importance_weights(batch).reshape(flag.shape)
    torch.testing.assert_close(ratio[flag], torch.ones_like(ratio[flag]))
    assert not torch.allclose(ratio[~flag], torch.ones_like(ratio[~flag]))
    # and the stored distribution parameters are the acting policy's
    torch.testing.assert_close(batch["loc"][flag], pi.mean[flag])
    torch.testing.assert_close(batch["loc"][~flag], mu.mean[~flag])


def test_mixed_policy_needs_a_batched_env_with_spare_copies():
    loss = make_dual()
    policy = MixedCollectionPolicy(loss.behavior_actor, loss.target_actor, 2)
    with pytest.raises(ValueError, match="more env copies"):
        policy(TensorDict(observation=torch.randn(2, OBS_DIM, dtype=torch.float64), batch_size=[2]))
    with pytest.raises(ValueError, match="num_target"):
        MixedCollectionPolicy(loss.behavior_actor, loss.target_actor, 0)


def test_adaptive_beta_falls_when_the_bonus_lowers_extrinsic_advantage_and_recovers():
    weight = AdaptiveBonusWeight(beta=0.5, lr=0.1)
    g = torch.Generator().manual_seed(0)
    # synthetic batch: μ's actions are worse than π's under the extrinsic reward
    worse = -0.5 + torch.randn(512, generator=g)
    betas = [weight.update(worse) for _ in range(20)]
    assert all(b2 < b1 for b1, b2 in zip([0.5, *betas], betas))
    assert betas[-1] < 0.5 / 1.5
    better = 0.5 + torch.randn(512, generator=g)
    recovered = [weight.update(better) for _ in range(100)]
    assert recovered[-1] == pytest.approx(0.5) and float(weight.alpha) == 0.0
    # the state is a buffer: it survives a checkpoint
    clone = AdaptiveBonusWeight(beta=0.5, lr=0.1)
    weight.update(worse)
    clone.load_state_dict(weight.state_dict())
    assert clone.value == weight.value < 0.5


def test_adaptive_beta_gap_is_the_clipped_normalised_mean():
    assert AdaptiveBonusWeight.gap(torch.tensor([1.0, 3.0])) == pytest.approx(1.0)
    assert AdaptiveBonusWeight.gap(torch.tensor([-0.1, 0.1, -0.3])) == pytest.approx(
        float(torch.tensor([-0.1, 0.1, -0.3]).mean() / torch.tensor([-0.1, 0.1, -0.3]).std()))
    with pytest.raises(ValueError, match="beta"):
        AdaptiveBonusWeight(beta=-1.0)
