"""Behaviour check: TRPO learns a simple task through the whole pipeline."""
from curiosity_rl.training.config import load_config
from curiosity_rl.training.loop import train


def test_trpo_solves_inverted_pendulum(tmp_path):
    # Measured: deterministic return 1000 (the maximum) from 20k frames on, seed 0; a random
    # policy scores ~5-10 and the untrained mean action ~10-60. 30k frames take ~40 s here.
    cfg = load_config("configs/base.yaml", [
        "env.name=InvertedPendulum-v5", "collector.total_frames=30720", "eval.every_frames=1000000",
        "eval.episodes=3", "logger.progress_bar=false", f"output_dir={tmp_path / 'ip'}",
    ])
    summary = train(cfg).summary
    assert summary["final_eval_return_mean"] >= 900, summary
