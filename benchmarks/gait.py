#!/usr/bin/env python
"""Is a locomotion policy walking, standing, or running on its back?

    python benchmarks/gait.py 1M          # reads runs/bench/1M/*/checkpoints/last.pt

The report says every TRPO-EXP variant makes Walker2d "lazy". On Hopper-v5 and Walker2d-v5
the per-step reward is ``x_velocity + healthy_reward(=1) - 1e-3·|a|²``, so from an
evaluation episode's return R and length L the mean forward speed is
``(R - L) / L`` m/s (a slight underestimate: the control cost, at most 0.003 (Hopper) /
0.006 (Walker2d) per step, is counted as standing still). A policy that survives the full
1000 steps at a speed near 0 is "lazy": it earns the healthy reward without walking.

HalfCheetah-v5 never terminates, so its returns split by posture instead: the final policy
is rolled out for one deterministic 1000-step episode and the share of steps with the torso
upside down (cos(rooty) < 0, rooty = observation[1] after undoing the run's observation
normalisation) is reported; a policy above 0.5 runs on its back.

The final evaluation (5 deterministic episodes, returns and lengths) is read from each run's
last checkpoint; the per-run figures go to ``benchmarks/results/gait_<tag>.json`` and
markdown tables (medians over seeds) are printed.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from summarize import LABELS, split  # noqa: E402

from curiosity_rl.training.checkpoint import load_checkpoint  # noqa: E402

HALFCHEETAH = "HalfCheetah-v5"

HEALTHY_REWARD = {"Hopper-v5": 1.0, "Walker2d-v5": 1.0}
LAZY_SPEED = 0.5  # m/s: below this over a full-length episode the agent mostly stands


def halfcheetah_posture(run_dir: Path) -> tuple[float, float]:
    """(return, share of steps with cos(rooty) < 0) of one deterministic 1000-step episode."""
    import torch

    from curiosity_rl.experiments.evaluate import load_run, rollout_raw

    td, obs = rollout_raw(load_run(run_dir), max_steps=1000)
    return float(td["next", "reward"].sum()), float((torch.cos(obs[:, 1]) < 0).float().mean())


def _algo(config: str) -> str:
    """The algorithm of a benchmark config (``trpo_hopper`` -> ``trpo``); a config outside
    summarize.LABELS (e.g. ``screen/dual_hopper_synckl``) is its own row."""
    algo = split(config)[0]
    return algo if algo in LABELS else config


def _order(algo: str) -> tuple:
    return (list(LABELS).index(algo), "") if algo in LABELS else (len(LABELS), algo)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("tag", help="runs/bench/<tag> and benchmarks/results/learning/<tag>")
    args = parser.parse_args()
    records = []
    for result in sorted((ROOT / "benchmarks" / "results" / "learning" / args.tag).glob("*.json")):
        rec = json.loads(result.read_text())
        env = rec["summary"]["env"]
        if env not in HEALTHY_REWARD and env != HALFCHEETAH:
            continue
        ckpt_path = ROOT / "runs" / "bench" / args.tag / result.stem / "checkpoints" / "last.pt"
        if not ckpt_path.exists():
            print(f"skip {result.stem}: no checkpoint at {ckpt_path}", file=sys.stderr)
            continue
        if env == HALFCHEETAH:
            ret, upside_down = halfcheetah_posture(ckpt_path.parents[1])
            records.append({"run": result.stem, "config": rec["config"], "env": env, "seed": rec["summary"]["seed"],
                            "final_eval_return": rec["summary"]["final_eval_return_mean"],
                            "posture_episode_return": ret, "upside_down_fraction": upside_down})
            continue
        last = load_checkpoint(ckpt_path, algorithm=rec["summary"]["algorithm"], env=env)["last_eval"]
        speeds = [(r - HEALTHY_REWARD[env] * n) / n for r, n in zip(last["returns"], last["lengths"])]
        records.append({"run": result.stem, "config": rec["config"], "env": env, "seed": rec["summary"]["seed"],
                        "returns": last["returns"], "lengths": last["lengths"], "forward_speed": speeds})
    out = ROOT / "benchmarks" / "results" / f"gait_{args.tag}.json"
    out.write_text(json.dumps(records, indent=1) + "\n")

    groups = defaultdict(list)
    for r in records:
        if r["env"] in HEALTHY_REWARD:
            groups[(_algo(r["config"]), r["env"])].append(r)
    print("| task | algorithm | seeds | episode length (median) | forward speed m/s (median; per seed) | lazy seeds |")
    print("| --- | --- | --- | --- | --- | --- |")
    for (algo, task), rs in sorted(groups.items(), key=lambda kv: (kv[0][1], _order(kv[0][0]))):
        per_seed = [statistics.mean(r["forward_speed"]) for r in rs]
        lengths = [statistics.mean(r["lengths"]) for r in rs]
        lazy = sum(1 for s, n in zip(per_seed, lengths) if s < LAZY_SPEED and n >= 999)
        print(f"| {rs[0]['env']} | {LABELS.get(algo, algo)} | {','.join(str(r['seed']) for r in rs)} | "
              f"{statistics.median(lengths):.0f} | {statistics.median(per_seed):.2f} "
              f"({', '.join(f'{s:.2f}' for s in per_seed)}) | {lazy} of {len(rs)} |")
    cheetah = defaultdict(list)
    for r in records:
        if r["env"] == HALFCHEETAH:
            cheetah[_algo(r["config"])].append(r)
    if cheetah:
        print()
        print("| task | algorithm | seeds | final return per seed | share of steps upside down per seed | seeds on their back |")
        print("| --- | --- | --- | --- | --- | --- |")
        for algo in sorted(cheetah, key=_order):
            rs = cheetah[algo]
            seeds = ",".join(str(r["seed"]) for r in rs)
            finals = ", ".join(format(r["final_eval_return"], ".0f") for r in rs)
            shares = ", ".join(format(r["upside_down_fraction"], ".2f") for r in rs)
            flipped = sum(r["upside_down_fraction"] > 0.5 for r in rs)
            print(f"| {HALFCHEETAH} | {LABELS.get(algo, algo)} | {seeds} | {finals} | {shares} | {flipped} of {len(rs)} |")
    print(f"wrote {out.relative_to(ROOT)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
