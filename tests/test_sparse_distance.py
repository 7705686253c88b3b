"""benchmarks/sparse_distance.py on a real (tiny) sparse cheetah run: the distances it reports are the
simulator's own, and the return it recomputes is the steps past the run's threshold."""
from __future__ import annotations

import json
from pathlib import Path

from benchmarks import sparse_distance
from curiosity_rl.training.config import load_config
from curiosity_rl.training.loop import train

CONFIGS = Path(__file__).resolve().parents[1] / "configs"


def test_distances_of_a_tiny_sparse_run(tmp_path):
    run_dir = tmp_path / "runs" / "trpo_cheetah" / "trpo_SparseHalfCheetah-v5_s0"
    cfg = load_config(str(CONFIGS / "sparse" / "trpo_cheetah.yaml"), [
        "collector.total_frames=2048", "env.max_episode_steps=30", "env.sparse_threshold=0.05",
        "eval.every_frames=2048", "eval.episodes=1", "eval.final_episodes=1", "logger.progress_bar=false",
        f"output_dir={run_dir}"])
    train(cfg)
    result = sparse_distance.main(["--runs-dir", str(tmp_path / "runs"), "--tag", "t", "--episodes", "2",
                                   "--out", str(tmp_path)])
    (run,) = result["runs"]
    assert run["config"] == "trpo_cheetah" and run["threshold"] == 0.05 and run["frames"] == 2048
    for ep in run["episodes"]:
        assert ep["steps"] == 30 and ep["furthest_x"] >= ep["final_x"]
        # the sparse return is the number of steps past the threshold, which the share counts too
        assert ep["return"] == round(ep["share_past"] * ep["steps"])
    assert json.loads((tmp_path / "sparse_distance_t.json").read_text())["table"] == result["table"]
