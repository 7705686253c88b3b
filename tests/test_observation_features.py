"""ObservationFeatures (novelty.features): the novelty model sees only the chosen observation features,
for the learned models and the count model, through the reward transform and the config."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest
import torch
from tensordict import TensorDict

from curiosity_rl.modules import ObservationFeatures, RNDNovelty, SimHashNovelty
from curiosity_rl.training.config import ConfigError, load_config
from curiosity_rl.training.loop import train
from curiosity_rl.transforms import NoveltyRewardTransform

ROOT = Path(__file__).resolve().parents[1]
FEATURES = [1, 3, 4]


def test_novelty_loss_and_stats_are_the_inner_models_on_the_selected_features():
    torch.manual_seed(0)
    inner = RNDNovelty(len(FEATURES))
    twin = RNDNovelty(len(FEATURES))
    twin.load_state_dict(inner.state_dict())
    model = ObservationFeatures(inner, FEATURES, obs_dim=6)
    obs = torch.randn(32, 6)
    model.update_obs_stats(obs)
    twin.update_obs_stats(obs[:, FEATURES])
    assert torch.equal(model.model.obs_stats.mean, twin.obs_stats.mean)
    assert torch.equal(model(obs), twin(obs[:, FEATURES]))
    assert torch.equal(model.loss(obs), twin.loss(obs[:, FEATURES]))
    model.loss(obs).backward()
    assert all(p.grad is not None for p in model.parameters())  # the predictor's, through the wrapper
    moved = obs.clone()
    moved[:, [0, 2, 5]] += 50.0  # features it does not see
    assert torch.equal(model(moved), model(obs))
    moved[:, 3] += 50.0
    assert not torch.equal(model(moved), model(obs))


def test_a_count_model_counts_the_selected_features():
    model = ObservationFeatures(SimHashNovelty(2, bits=8), [0, 2], obs_dim=3)
    assert model.counts_visits
    obs = torch.tensor([[1.0, 5.0, -1.0], [1.0, -7.0, -1.0]])  # equal on features 0 and 2
    model.update_obs_stats(torch.randn(64, 3))
    model.count(obs)
    assert model(obs).squeeze(-1).tolist() == pytest.approx([2 ** -0.5] * 2)  # one code, two visits


def test_the_reward_transform_pays_no_bonus_for_an_unseen_feature():
    torch.manual_seed(0)
    model = ObservationFeatures(RNDNovelty(2), [1, 2], obs_dim=3)
    transform = NoveltyRewardTransform(model, beta=1.0, normalization="none")
    obs = torch.randn(8, 3)
    moved = obs.clone()
    moved[:, 0] = -40.0  # a far-away torso x, say

    def bonus(o):
        td = TensorDict({"next": {"observation": o, "reward": torch.zeros(8, 1)}}, batch_size=[8])
        return transform(td)["next", "intrinsic_reward"]

    assert torch.equal(bonus(obs), bonus(moved))


def test_errors_name_the_problem():
    with pytest.raises(ValueError, match="distinct"):
        ObservationFeatures(RNDNovelty(2), [1, 1], obs_dim=3)
    with pytest.raises(ValueError, match=r"in \[0, 3\)"):
        ObservationFeatures(RNDNovelty(2), [1, 3], obs_dim=3)
    with pytest.raises(ValueError, match="takes 3 features but 2"):
        ObservationFeatures(RNDNovelty(3), [0, 1], obs_dim=3)
    with pytest.raises(ValueError, match=r"shape \[\.\.\., 3\]"):
        ObservationFeatures(RNDNovelty(2), [0, 1], obs_dim=3)(torch.zeros(4, 2))
    cheetah = str(ROOT / "configs" / "sparse" / "trpo_rnd_cheetah.yaml")
    with pytest.raises(ConfigError, match=r"^novelty.features: must be distinct"):
        load_config(cheetah, ["novelty.features=[1,1]"])
    with pytest.raises(ConfigError, match=r"^novelty.features\[0\]: must be >= 0"):
        load_config(cheetah, ["novelty.features=[-1]"])


def test_train_py_refuses_an_index_past_the_observation_in_one_line(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, str(ROOT / "scripts" / "train.py"), "--config",
                           str(ROOT / "configs" / "sparse" / "trpo_rnd_cheetah.yaml"), "novelty.features=[0,18]",
                           f"output_dir={out}"], capture_output=True, text=True, cwd=ROOT,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert proc.returncode == 2, proc.stderr
    # the simulator's own deprecation warnings may come first; the error is one line, with no traceback
    assert proc.stderr.strip().splitlines()[-1] == (
        "error: novelty.features: indices must lie in [0, 18) for this task's 18 observation features, got [0, 18]")
    assert "Traceback" not in proc.stderr
    assert not out.exists()


def test_a_run_whose_bonus_leaves_out_the_torso_x(tmp_path):
    features = list(range(1, 18))  # SparseHalfCheetah-v5's observation without feature 0, the torso's x
    cfg = load_config(str(ROOT / "configs" / "sparse" / "trpo_rnd_cheetah.yaml"), [
        "collector.total_frames=2048", "novelty.warmup_frames=1024", f"novelty.features={features}",
        "eval.every_frames=2048", "eval.episodes=1", "logger.progress_bar=false", f"output_dir={tmp_path / 'run'}"])
    result = train(cfg)
    assert result.summary["frames"] == 2048
    state = torch.load(tmp_path / "run" / "checkpoints" / "last.pt", weights_only=False)
    novelty = state["modules"]["novelty_model"] if "modules" in state else state["agent"]["modules"]["novelty_model"]
    assert novelty["features"].tolist() == features
    assert novelty["model.obs_stats.mean"].shape == (17,)


def test_the_shipped_xpos_config_is_the_rnd_config_with_the_bonus_on_x_alone():
    """configs/sparse/trpo_rnd_xpos_cheetah.yaml resolves to exactly what its screening runs were given
    (trpo_rnd_cheetah.yaml with ``novelty.features=[0]``), so those runs are runs of the file."""
    shipped = load_config(str(ROOT / "configs" / "sparse" / "trpo_rnd_xpos_cheetah.yaml"), [])
    screened = load_config(str(ROOT / "configs" / "sparse" / "trpo_rnd_cheetah.yaml"), ["novelty.features=[0]"])
    assert shipped == screened and shipped.novelty.features == [0]
