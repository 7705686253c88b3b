#!/usr/bin/env python
"""The seed-0 probes of cartpole-swingup_sparse's levers (BENCHMARKS.md section 3), as one table.

    python benchmarks/sparse_levers.py

Each probe is one `benchmarks/learning.py --tag probe_<lever> --frames 500000 --seeds 0
--configs ... --set ...` run (the commands are in BENCHMARKS.md); this script reads their
JSON records under benchmarks/results/learning/probe_*/ (after the seed-0 cartpole runs of
sparse_500k, the settings as configured) and prints, per run, the task, the
settings that differ from configs/sparse/, the final deterministic evaluation and the best
one (5 episodes every 25k frames).
"""
from __future__ import annotations

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHOWN = ("env.action_repeat", "collector.frames_per_batch", "trpo.max_kl", "model.init_log_std", "value.gamma")
DEFAULTS = {"env.action_repeat": 1, "collector.frames_per_batch": 1024, "trpo.max_kl": 0.01,
            "model.init_log_std": 0.0, "value.gamma": 0.99}


def settings(cfg: dict) -> str:
    flat = {
        "env.action_repeat": cfg["env"].get("action_repeat", 1),
        "collector.frames_per_batch": cfg["collector"]["frames_per_batch"],
        "trpo.max_kl": cfg["trpo"]["max_kl"], "model.init_log_std": cfg["model"]["init_log_std"],
        "value.gamma": cfg["value"]["gamma"],
    }
    changed = [f"{k.split('.')[-1]} {flat[k]:g}" for k in SHOWN if flat[k] != DEFAULTS[k]]
    if cfg["algorithm"] != "trpo" and cfg["novelty"]["beta"] != 0.5:  # configs/sparse/ sets beta 0.5
        changed.append(f"beta {cfg['novelty']['beta']:g}")
    return ", ".join(changed) or "configs/sparse/ as is"


def main() -> None:
    print("| probe | task | algorithm | seed | settings | frames | final eval | best eval |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    learning = ROOT / "benchmarks" / "results" / "learning"
    baseline = sorted(learning.glob("sparse_500k/*cartpole_s0.json"))  # the section's own seed-0 runs
    for path in baseline + sorted(learning.glob("probe_*/*.json")):
        rec = json.loads(path.read_text())
        cfg, summary = rec["resolved_config"], rec["summary"]
        best = max(p["eval_return"] for p in rec["eval_curve"])
        print(f"| {path.parent.name} | {cfg['env']['name']} | {cfg['algorithm']} | {cfg['seed']} | {settings(cfg)} | "
              f"{summary['frames'] / 1e6:.1f}M | {summary['final_eval_return_mean']:.1f} | {best:.1f} |")


if __name__ == "__main__":
    main()
