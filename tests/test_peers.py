"""benchmarks/peers.py: both sides really get the same seed, frames and evaluation.

sb3-contrib is in the ``test`` extra: a missing sb3_contrib fails this module (no skip).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import sb3_contrib  # noqa: F401  (an ImportError must fail, never skip)

ROOT = Path(__file__).resolve().parents[1]
from benchmarks import peers  # noqa: E402


def _run_cli(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"), PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "benchmarks.peers", *args],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)


def test_both_sides_same_seed_frames_and_evaluation(tmp_path):
    results, runs = tmp_path / "results", tmp_path / "runs"
    args = ["--tag", "tiny", "--frames", "4096", "--tasks", "Hopper-v5", "--seeds", "3",
            "--sides", "ours", "sb3", "--sb3-set", "n_steps=512",
            "--results-dir", str(results), "--runs-dir", str(runs)]
    proc = _run_cli(*args)
    assert proc.returncode == 0, proc.stderr[-3000:]
    ours = json.loads((results / "ours_Hopper-v5_s3.json").read_text())
    sb3 = json.loads((results / "sb3_Hopper-v5_s3.json").read_text())
    for r, side in ((ours, "ours"), (sb3, "sb3")):
        assert r["side"] == side and r["task"] == "Hopper-v5"
        assert r["seed"] == 3
        assert r["frames_requested"] == 4096
        assert r["frames"] == 4096  # frames actually trained (summary.json / model.num_timesteps)
        assert r["eval_episodes"] == len(r["eval_returns"]) == len(r["eval_lengths"]) == 10
        assert r["eval_seed"] == 3 + peers.EVAL_SEED_OFFSET
    # the seed really reached each side's trainer
    assert ours["hyperparameters"]["seed"] == 3
    assert ours["hyperparameters"]["env"]["name"] == "Hopper-v5"
    assert ours["hyperparameters"]["collector"]["total_frames"] == 4096
    assert sb3["hyperparameters"]["used"]["n_steps"] == 512
    assert (results / "table.md").read_text().count("Hopper-v5") == 1

    # a restart skips finished runs (nothing retrained: the files are untouched)
    mtimes = {p: p.stat().st_mtime_ns for p in results.glob("*_s3.json")}
    proc = _run_cli(*args)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "seed 3 (4096 frames) ..." not in proc.stdout
    assert {p: p.stat().st_mtime_ns for p in results.glob("*_s3.json")} == mtimes


def test_budget_must_match_every_sides_batch():
    # 100k: 100352 = 49 * 2048 = 98 * 1024
    peers.check_budget(peers.BUDGETS["100k"], ["ours", "sb3", "sb3_zoo"], peers.TASKS, {}, [])
    peers.check_budget(peers.BUDGETS["1M"], ["ours", "sb3", "sb3_zoo"], peers.TASKS, {}, [])
    with pytest.raises(SystemExit, match="not a multiple"):
        peers.check_budget(100_000, ["ours", "sb3"], ["Hopper-v5"], {}, [])
    with pytest.raises(SystemExit, match="not a multiple"):  # 3072 = 3 * 1024 but not 2048-aligned
        peers.check_budget(3072, ["ours", "sb3"], ["Hopper-v5"], {}, [])


def test_zoo_hyperparameters_and_table():
    assert peers.sb3_hyperparameters("sb3_zoo", "Reacher-v5") is None  # the zoo has no entry
    hc = peers.sb3_hyperparameters("sb3_zoo", "HalfCheetah-v5")
    assert hc["target_kl"] == 0.04 and hc["normalize"] and peers.sb3_batch(hc) == 2048
    assert peers.sb3_batch(peers.sb3_hyperparameters("sb3", "Hopper-v5")) == 2048
    recs = [{"task": "Reacher-v5", "side": s, "seed": k, "frames": 8, "eval_return_mean": v}
            for s, vals in (("ours", [-5, -6, -7]), ("sb3", [-10, -12, -14])) for k, v in enumerate(vals)]
    text = peers.table(recs)
    assert "| Reacher-v5 | -6.0 (0,1,2) | -12.0 (0,1,2) | 2.00† | yes |" in text


def test_an_ours_only_tag_borrows_the_other_sides_runs_of_equal_budget_and_seeds():
    ours = [{"task": "Hopper-v5", "side": "ours", "seed": k, "frames": 8, "eval_return_mean": 10.0 + k} for k in (0, 1)]
    sb3 = [{"task": "Hopper-v5", "side": s, "seed": k, "frames": 8, "eval_return_mean": 5.0}
           for s in ("ours", "sb3") for k in (0, 1, 2)]
    merged = peers.with_sides_from(ours, sb3)
    assert [r for r in merged if r["side"] == "ours"] == ours  # the tag's own side is never replaced
    assert sorted(r["seed"] for r in merged if r["side"] == "sb3") == [0, 1]  # only the seeds we have
    assert "| Hopper-v5 | 10.5 (0,1) | 5.0 (0,1) | 2.10 | yes |" in peers.table(merged)
    with pytest.raises(ValueError, match="frames"):
        peers.with_sides_from(ours, [dict(r, frames=16) for r in sb3])
    with pytest.raises(ValueError, match="seeds"):
        peers.with_sides_from(ours, [r for r in sb3 if r["seed"] == 0])


def test_sb3_side_takes_the_sparse_tasks_options(tmp_path):
    """--sb3-env-set reaches gymnasium.make for training and evaluation: a 50-step SparseHalfCheetah-v5
    with an unreachable threshold (every return 0), recorded in the run's JSON."""
    results = tmp_path / "results"
    proc = _run_cli("--tag", "sparse", "--frames", "2048", "--tasks", "SparseHalfCheetah-v5", "--seeds", "0",
                    "--sides", "sb3", "--sb3-set", "n_steps=1024", "--sb3-env-set", "threshold=1000",
                    "max_episode_steps=50", "--results-dir", str(results), "--runs-dir", str(tmp_path / "runs"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    rec = json.loads((results / "sb3_SparseHalfCheetah-v5_s0.json").read_text())
    assert rec["env_kwargs"] == {"threshold": 1000, "max_episode_steps": 50}
    assert rec["eval_lengths"] == [50] * 10 and rec["eval_returns"] == [0.0] * 10


def test_sb3_side_runs_a_dm_control_task_with_an_action_repeat(tmp_path):
    """A dm-control ``domain-task`` reaches sb3 through our gymnasium copy, each action held for 4
    simulator steps: --frames counts simulator steps (1024 = 256 policy steps), the 1000-step
    cartpole episode is 250 policy steps, and the record says so."""
    results = tmp_path / "results"
    proc = _run_cli("--tag", "dmc", "--frames", "1024", "--tasks", "cartpole-swingup_sparse", "--seeds", "0",
                    "--sides", "sb3", "--sb3-set", "n_steps=256", "--sb3-action-repeat", "4",
                    "--results-dir", str(results), "--runs-dir", str(tmp_path / "runs"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    rec = json.loads((results / "sb3_cartpole-swingup_sparse_s0.json").read_text())
    assert (rec["frames"], rec["policy_steps"], rec["action_repeat"], rec["batch_frames"]) == (1024, 256, 4, 1024)
    assert rec["eval_lengths"] == [250] * 10
    assert all(0.0 <= r <= 1000.0 for r in rec["eval_returns"])
    assert rec["overrides"]["sb3_action_repeat"] == 4


def test_sb3_budget_counts_simulator_frames_under_an_action_repeat():
    peers.check_budget(8192, ["sb3"], ["cartpole-swingup_sparse"], {}, [], sb3_action_repeat=4)
    with pytest.raises(SystemExit, match="not a multiple"):  # 4096 frames = 1024 policy steps < one rollout
        peers.check_budget(4096, ["sb3"], ["cartpole-swingup_sparse"], {}, [], sb3_action_repeat=4)


def test_sb3_env_options_are_refused_on_a_dm_control_task():
    with pytest.raises(SystemExit, match="gymnasium ids only"):
        peers.sb3_env_factory("cartpole-swingup_sparse", {"threshold": 20})
