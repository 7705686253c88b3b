"""python -m benchmarks.learning: the multi-seed runner on experiments/sweep.py writes one record per
(config, seed) that the table scripts read, and a rerun skips what has a record."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import yaml

from benchmarks import common

ROOT = Path(__file__).resolve().parents[1]
ENV = {**os.environ, "MUJOCO_GL": "egl", "RAY_USAGE_STATS_ENABLED": "0"}
TINY = ["collector.frames_per_batch=256", "eval.episodes=1", "value.epochs=1", "eval.every_frames=256"]


def _learning(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "benchmarks.learning", "--tag", "tiny", "--frames", "512",
                           "--num-cpus", "2", "--results-dir", str(tmp_path / "results"),
                           "--runs-dir", str(tmp_path / "runs"), *args],
                          cwd=ROOT, env=ENV, capture_output=True, text=True, timeout=600)


def test_each_config_and_seed_gets_a_record_and_a_rerun_skips_it(tmp_path):
    proc = _learning(tmp_path, "--configs", "base", "--seeds", "0", "1", "--set", *TINY)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    results = tmp_path / "results" / "tiny"
    runs = common.load_runs(results, "base")
    assert sorted(runs) == [0, 1]
    for seed, rec in runs.items():
        run_dir = tmp_path / "runs" / "tiny" / "base" / f"trpo_Hopper-v5_s{seed}"
        assert rec["config"] == "base" and rec["overrides"] == TINY
        assert rec["summary"] == json.loads((run_dir / "summary.json").read_text())
        assert rec["summary"]["seed"] == seed and rec["summary"]["frames"] == 512
        # the config the run resolved, as train.py saved it
        saved = yaml.safe_load((run_dir / "config.yaml").read_text())
        assert rec["resolved_config"]["seed"] == seed and rec["resolved_config"]["value"] == saved["value"]
        assert [p["frames"] for p in rec["eval_curve"]] == [256, 512]
        assert common.final(rec) == rec["summary"]["final_eval_return_mean"]
    # each record is written as its run ends: seed 0's before seed 1's run started
    started_1 = (tmp_path / "runs" / "tiny" / "base" / "trpo_Hopper-v5_s1" / "config.yaml").stat().st_mtime
    assert (results / "base_s0.json").stat().st_mtime <= started_1
    again = _learning(tmp_path, "--configs", "base", "--seeds", "0", "1", "--set", *TINY)
    assert again.returncode == 0 and "skip base_s0 (done)" in again.stdout and "[sweep]" not in again.stdout


def test_an_unknown_config_or_key_is_refused(tmp_path):
    proc = _learning(tmp_path, "--configs", "no_such_config")
    assert proc.returncode == 2 and "configs/no_such_config.yaml" in proc.stderr
    proc = _learning(tmp_path, "--configs", "base", "--seeds", "0", "--set", "trpo.max_kll=0.1")
    assert proc.returncode == 2 and "max_kll" in proc.stderr
