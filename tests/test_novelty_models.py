"""Novelty models (report sec. 5.1.2-5.1.3) and the NoveltyLoss that trains them."""
from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from torchrl.objectives import LossModule

from curiosity_rl.modules.novelty import AutoencoderNovelty, RNDNovelty
from curiosity_rl.objectives.novelty_loss import NoveltyLoss

OBS_DIM = 11
MODELS = {"autoencoder": AutoencoderNovelty, "rnd": RNDNovelty}


def _visited_and_far_states(seed: int = 0) -> tuple[torch.Tensor, torch.Tensor]:
    """States on a 2-d linear manifold of R^11 (compressible, as states of a real
    system are) and states well off it."""
    gen = torch.Generator().manual_seed(seed)
    basis = torch.randn(2, OBS_DIM, generator=gen)
    latent = torch.randn(256, 2, generator=gen)
    visited = latent @ basis + 0.05 * torch.randn(256, OBS_DIM, generator=gen) + 1.0
    far = visited + 3.0 * visited.std(0) * torch.randn(256, OBS_DIM, generator=gen)
    return visited, far


def _train(model, obs: torch.Tensor, steps: int = 300, lr: float = 3e-3) -> None:
    optim = torch.optim.Adam(model.parameters(), lr=lr)
    for _ in range(steps):
        optim.zero_grad()
        model.loss(obs).backward()
        optim.step()


@pytest.mark.parametrize("name", list(MODELS))
def test_training_lowers_novelty_of_visited_states(name):
    torch.manual_seed(0)
    model = MODELS[name](OBS_DIM)
    visited, far = _visited_and_far_states()
    model.update_obs_stats(visited)
    with torch.no_grad():
        before = model(visited).mean()
    _train(model, visited)
    with torch.no_grad():
        after = model(visited).mean()
        far_after = model(far).mean()
    assert after < 0.1 * before
    assert after < 0.1 * far_after


@pytest.mark.parametrize("name", list(MODELS))
@pytest.mark.parametrize("batch_shape", [(), (5,), (2, 3)])
def test_output_shape_and_gradient(name, batch_shape):
    model = MODELS[name](OBS_DIM)
    novelty = model(torch.randn(*batch_shape, OBS_DIM))
    assert novelty.shape == (*batch_shape, 1)
    assert (novelty >= 0).all()
    loss = model.loss(torch.randn(*batch_shape, OBS_DIM))
    assert loss.shape == ()
    loss.backward()
    grads = [p.grad for p in model.parameters()]
    assert all(g is not None for g in grads) and any(g.abs().sum() > 0 for g in grads)


def test_autoencoder_novelty_is_reconstruction_mse_in_normalised_space():
    torch.manual_seed(0)
    model = AutoencoderNovelty(OBS_DIM)
    obs = 3.0 * torch.randn(64, OBS_DIM) + 2.0
    model.update_obs_stats(obs)
    normed = ((obs - model.obs_stats.mean) / model.obs_stats.std).clamp(-5, 5)
    expected = (model.decoder(model.encoder(normed)) - normed).pow(2).mean(-1, keepdim=True)
    torch.testing.assert_close(model(obs), expected)


def test_rnd_novelty_is_embedding_mse_in_normalised_space():
    torch.manual_seed(0)
    model = RNDNovelty(OBS_DIM, embedding_dim=16)
    obs = 3.0 * torch.randn(64, OBS_DIM) - 1.0
    model.update_obs_stats(obs)
    normed = ((obs - model.obs_stats.mean) / model.obs_stats.std).clamp(-5, 5)
    expected = (model.predictor(normed) - model.target(normed)).pow(2).mean(-1, keepdim=True)
    torch.testing.assert_close(model(obs), expected)


@pytest.mark.parametrize(
    ("obs_dim", "expected"), [(11, 2), (17, 4), (4, 1), (3, 1), (2, 1)]
)
def test_autoencoder_default_bottleneck_is_smaller_than_input(obs_dim, expected):
    model = AutoencoderNovelty(obs_dim)
    assert model.bottleneck == expected < obs_dim
    assert model.encoder[-1].out_features == expected
    assert model.decoder[-1].out_features == obs_dim


def test_rnd_target_is_frozen_and_not_a_parameter():
    torch.manual_seed(0)
    model = RNDNovelty(OBS_DIM)
    target_before = {k: v.clone() for k, v in model.target.state_dict().items()}
    names = [name for name, _ in model.named_parameters()]
    assert names and all(name.startswith("predictor.") for name in names)
    assert list(model.target.parameters()) == []
    assert not any(t.requires_grad for t in model.target.state_dict().values())
    target_ids = {id(t) for t in model.target.state_dict().values()}
    assert not any(id(p) in target_ids for p in model.parameters())
    # the target is still part of the checkpoint
    assert {f"target.{k}" for k in target_before} <= set(model.state_dict())

    predictor_before = [p.clone() for p in model.parameters()]
    visited, _ = _visited_and_far_states()
    model.update_obs_stats(visited)
    # weight decay would move any tensor the optimiser sees, even one without gradient
    optim = torch.optim.AdamW(model.parameters(), lr=1e-2, weight_decay=0.1)
    for _ in range(50):
        optim.zero_grad()
        model.loss(visited).backward()
        optim.step()
    for key, value in model.target.state_dict().items():
        assert torch.equal(value, target_before[key]), key
    assert any(not torch.equal(p, q) for p, q in zip(model.parameters(), predictor_before))


@pytest.mark.parametrize("name", list(MODELS))
def test_state_dict_round_trip(name):
    torch.manual_seed(0)
    model = MODELS[name](OBS_DIM)
    visited, far = _visited_and_far_states()
    model.update_obs_stats(visited)
    _train(model, visited, steps=20)
    state = model.state_dict()
    assert {"obs_stats.mean", "obs_stats.var", "obs_stats.count"} <= set(state)

    torch.manual_seed(1)
    restored = MODELS[name](OBS_DIM)
    obs = torch.cat([visited, far])
    assert not torch.equal(restored(obs), model(obs))
    restored.load_state_dict(state)
    assert torch.equal(restored(obs), model(obs))
    assert torch.equal(restored.obs_stats.mean, model.obs_stats.mean)


@pytest.mark.parametrize("name", list(MODELS))
def test_obs_stats_update_clip_and_eval_freeze(name):
    model = MODELS[name](OBS_DIM)
    obs = 10.0 + 2.0 * torch.randn(512, OBS_DIM)
    model.update_obs_stats(obs)
    assert torch.allclose(model.obs_stats.mean, obs.mean(0), atol=1e-3)
    assert (model.normalize_obs(1e6 * torch.ones(3, OBS_DIM)) == 5.0).all()
    assert torch.isfinite(model(1e6 * torch.ones(3, OBS_DIM))).all()

    model.eval()
    mean = model.obs_stats.mean.clone()
    model.update_obs_stats(obs - 100.0)
    assert torch.equal(model.obs_stats.mean, mean)


def test_float64_observations_are_accepted():
    model = RNDNovelty(OBS_DIM)
    assert model(torch.randn(4, OBS_DIM, dtype=torch.float64)).dtype == torch.float32


@pytest.mark.parametrize("name", list(MODELS))
def test_wrong_observation_dim_raises(name):
    model = MODELS[name](OBS_DIM)
    with pytest.raises(ValueError, match=r"\[\.\.\., 11\]"):
        model(torch.randn(4, OBS_DIM + 1))
    with pytest.raises(ValueError, match=r"\[\.\.\., 11\]"):
        model.update_obs_stats(torch.randn(4, 3))
    with pytest.raises(ValueError):
        model(torch.tensor(1.0))


def test_bad_constructor_arguments_raise():
    with pytest.raises(ValueError, match="bottleneck"):
        AutoencoderNovelty(OBS_DIM, bottleneck=OBS_DIM)
    with pytest.raises(ValueError, match="bottleneck"):
        AutoencoderNovelty(OBS_DIM, bottleneck=0)
    with pytest.raises(ValueError, match="obs_dim >= 2"):
        AutoencoderNovelty(1)
    with pytest.raises(ValueError, match="activation"):
        RNDNovelty(OBS_DIM, activation="sigmoidish")
    with pytest.raises(ValueError, match="embedding_dim"):
        RNDNovelty(OBS_DIM, embedding_dim=0)
    with pytest.raises(ValueError, match="obs_dim"):
        RNDNovelty(0)
    with pytest.raises(ValueError, match="hidden_sizes"):
        RNDNovelty(OBS_DIM, hidden_sizes=(64, 0))
    assert isinstance(RNDNovelty(OBS_DIM, activation=torch.nn.Tanh).predictor[1], torch.nn.Tanh)


# ---------------------------------------------------------------- NoveltyLoss
def _batch(batch_shape, seed=0, requires_grad=False) -> TensorDict:
    gen = torch.Generator().manual_seed(seed)
    obs = torch.randn(*batch_shape, OBS_DIM, generator=gen).requires_grad_(requires_grad)
    return TensorDict({"next": {"observation": obs}}, batch_size=batch_shape)


def test_novelty_loss_conventions():
    model = RNDNovelty(OBS_DIM)
    loss_fn = NoveltyLoss(model)
    assert isinstance(loss_fn, LossModule)
    assert loss_fn.default_keys().next_observation == ("next", "observation")
    assert loss_fn.in_keys == [("next", "observation")]
    assert loss_fn.out_keys == ["loss_novelty", "novelty_mean"]
    assert {id(p) for p in loss_fn.parameters()} == {id(p) for p in model.parameters()}

    loss_fn.set_keys(next_observation=("next", "state"))
    assert loss_fn.in_keys == [("next", "state")]
    batch = _batch((8,))
    batch["next", "state"] = batch["next"].pop("observation")
    out = loss_fn(batch)
    assert out["loss_novelty"].requires_grad
    assert not out["novelty_mean"].requires_grad
    with pytest.raises(KeyError, match="set_keys"):
        loss_fn(_batch((8,)))
    with pytest.raises(ValueError, match="not an accepted"):
        loss_fn.set_keys(observation="observation")


@pytest.mark.parametrize("fraction", [0.0, -0.1, 1.5, float("nan")])
def test_novelty_loss_rejects_bad_update_fraction(fraction):
    with pytest.raises(ValueError, match=r"update_fraction must be in \(0, 1\]"):
        NoveltyLoss(RNDNovelty(OBS_DIM), update_fraction=fraction)


@pytest.mark.parametrize("batch_shape", [(100,), (2, 50)])
def test_update_fraction_trains_on_a_quarter_of_the_samples(batch_shape):
    torch.manual_seed(0)
    model = RNDNovelty(OBS_DIM)
    loss_fn = NoveltyLoss(
        model, update_fraction=0.25, generator=torch.Generator().manual_seed(0)
    )
    assert int(loss_fn.sample_mask(batch_shape).sum()) == 25
    # the same seed draws the same subset, which forward then uses
    loss_fn.generator.manual_seed(3)
    expected_mask = loss_fn.sample_mask(batch_shape)
    loss_fn.generator.manual_seed(3)
    batch = _batch(batch_shape, requires_grad=True)
    loss_fn(batch)["loss_novelty"].backward()
    used = batch["next", "observation"].grad.abs().sum(-1) > 0
    assert used.shape == batch_shape
    assert int(used.sum()) == 25
    assert torch.equal(used, expected_mask)

    full = NoveltyLoss(model, update_fraction=1.0)
    batch = _batch(batch_shape, requires_grad=True)
    full(batch)["loss_novelty"].backward()
    assert bool((batch["next", "observation"].grad.abs().sum(-1) > 0).all())


@pytest.mark.parametrize("batch_shape", [(128,), (2, 64)])
def test_novelty_loss_decreases_over_training(batch_shape):
    torch.manual_seed(0)
    model = AutoencoderNovelty(OBS_DIM) if len(batch_shape) == 1 else RNDNovelty(OBS_DIM)
    loss_fn = NoveltyLoss(model, update_fraction=0.5, update_obs_stats=False)
    visited, _ = _visited_and_far_states()
    obs = visited[:128].reshape(*batch_shape, OBS_DIM)
    batch = TensorDict({"next": {"observation": obs}}, batch_size=batch_shape)
    loss_fn.update_obs_stats(batch)
    optim = torch.optim.Adam(loss_fn.parameters(), lr=3e-3)
    first = loss_fn(batch)["novelty_mean"].item()
    for _ in range(200):
        optim.zero_grad()
        loss_fn(batch)["loss_novelty"].backward()
        optim.step()
    last = loss_fn(batch)
    assert last["novelty_mean"].item() < 0.3 * first
    assert last["loss_novelty"].shape == () and last["novelty_mean"].shape == ()


def test_novelty_loss_updates_obs_stats_only_when_asked():
    model = RNDNovelty(OBS_DIM)
    batch = _batch((2, 16))
    NoveltyLoss(model, update_obs_stats=False)(batch)
    assert model.obs_stats.count.item() < 1
    NoveltyLoss(model)(batch)
    assert model.obs_stats.count.item() == pytest.approx(32, abs=1e-3)
