#!/usr/bin/env python
"""Tables from benchmarks/results/learning/<tag>/*.json, in markdown.

    python benchmarks/summarize.py 1M          # per task x algorithm: seeds, median, mean ± std
    python benchmarks/summarize.py 1M --fps    # also the training frames/s
    python benchmarks/summarize.py 1M --last 3 # score = mean of the last 3 evaluations (less noisy)
    python benchmarks/summarize.py 1M --compact # mean ± std (n seeds) per cell, for the README

Every figure in BENCHMARKS.md that comes from a learning run is printed by this script from
the stored JSON (one file per run), so it can be traced to the run that produced it.
"""
from __future__ import annotations

import argparse
import json
import statistics
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LABELS = {"trpo": "TRPO", "trpo_ae": "TRPO-EXP AE", "trpo_rnd": "TRPO-EXP RND", "trpo_nrnd": "TRPO-EXP NRND",
          "dual": "Dual TRPO (RND, reward_std)", "ppo": "PPO"}
TASKS = {"hopper": "Hopper-v5", "walker": "Walker2d-v5", "halfcheetah": "HalfCheetah-v5", "humanoid": "Humanoid-v5"}


def split(config: str) -> tuple[str, str]:
    algo, _, task = config.rpartition("_")
    return algo, task


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("tag")
    parser.add_argument("--fps", action="store_true")
    parser.add_argument("--compact", action="store_true", help="cells are 'mean ± std (n)' only")
    parser.add_argument("--last", type=int, default=0,
                        help="score a run by the mean of its last N evaluations instead of the final one")
    args = parser.parse_args()
    runs = defaultdict(list)
    for path in sorted((ROOT / "benchmarks" / "results" / "learning" / args.tag).glob("*.json")):
        record = json.loads(path.read_text())
        runs[split(record["config"])].append(record)
    tasks = sorted({t for _, t in runs})
    algos = [a for a in LABELS if any((a, t) in runs for t in tasks)]
    header = "| task | " + " | ".join(LABELS[a] for a in algos) + " |"
    print(header)
    print("|" + " --- |" * (len(algos) + 1))
    for task in tasks:
        cells = []
        for algo in algos:
            records = runs.get((algo, task), [])
            if not records:
                cells.append("—")
                continue
            if args.last:
                returns = [statistics.mean(p["eval_return"] for p in r["eval_curve"][-args.last:]) for r in records]
            else:
                returns = [r["summary"]["final_eval_return_mean"] for r in records]
            seeds = ",".join(str(r["summary"]["seed"]) for r in records)
            spread = f" ± {statistics.stdev(returns):.0f}" if len(returns) > 1 else ""
            if args.compact:
                cells.append(f"{statistics.mean(returns):.0f}{spread} ({len(returns)})")
                continue
            cell = f"{statistics.median(returns):.0f} (mean {statistics.mean(returns):.0f}{spread}; seeds {seeds})"
            if args.fps:
                cell += f", {statistics.median(r['summary']['fps'] for r in records):.0f} f/s"
            cells.append(cell)
        print(f"| {TASKS.get(task, task)} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
