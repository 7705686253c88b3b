"""How often an untrained policy reaches a sparse locomotion task's reward, by episode length and threshold.

    python -m benchmarks.sparse_reach                                   # SparseHalfCheetah-v5, ~2 min
    python -m benchmarks.sparse_reach --tasks SparseHopper-v5 --episodes 500

A sparse task tells exploration methods apart only if the policy TRPO starts from almost never
reaches the reward: if it does on a few episodes of each early batch, plain TRPO gets a gradient
and needs no bonus. This benchmark measures that chance before any learning run is chosen.

Each episode runs the task (``curiosity_rl.envs.sparse``: the torso's x in the observation) to its
full length under one of two action rules, and the first ``H`` steps of it are read as an episode of
length ``H`` for every horizon asked for:

* ``initial_policy``: actions drawn from N(0, exp(init_log_std)^2) per dimension (configs/base.yaml's
  ``model.init_log_std``: 0, so unit variance), clipped to the action bounds on the way into the
  simulator. That is the library's Gaussian actor at initialisation, whose mean starts near 0 in every
  state (:mod:`curiosity_rl.modules.actor_critic`'s small last layer) and whose actions are clipped by
  ``ClipActionToSpec``;
* ``uniform``: ``action_space.sample()``.

Reported per rule, horizon and threshold on x: the share of episodes that spent any step past the
threshold (so earned a non-zero sparse return), the mean return (steps past it), and quantiles of the
furthest x reached. VIME (Houthooft et al., NeurIPS 2016: rllab's HalfCheetah, timestep 0.01 s and one
simulator step per action, and 500-step episodes in its released experiment script) gives its
SparseHalfCheetah 5 s of simulated time; gymnasium's HalfCheetah-v5 steps
0.05 s (timestep 0.01, frame skip 5), so its 1000-step episode is 50 s and 100 steps are VIME's 5 s.

Writes ``benchmarks/results/sparse_reach_<task>_<date>.json`` (command, commit, CPU model).
"""
from __future__ import annotations

import argparse
import datetime as _dt
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

from benchmarks.common import RESULTS, git_commit, machine, write_dated_result  # noqa: E402

RULES = ("initial_policy", "uniform")
QUANTILES = (0.5, 0.9, 0.99, 1.0)


def episode_x(env, rule: str, rng: np.random.Generator, seed: int, std: float) -> np.ndarray:
    """The torso's x after each step of one full episode of ``env`` (reset with ``seed``)."""
    env.reset(seed=seed)
    low, high = env.action_space.low, env.action_space.high
    xs = []
    while True:
        if rule == "uniform":
            action = rng.uniform(low, high).astype(env.action_space.dtype)
        else:
            action = np.clip(rng.normal(0.0, std, size=low.shape), low, high).astype(env.action_space.dtype)
        _, _, terminated, truncated, info = env.step(action)
        xs.append(info["x_position"])
        if terminated or truncated:
            return np.asarray(xs)


def summarize(trajectories: list[np.ndarray], horizons: list[int], thresholds: list[float]) -> dict:
    """Per horizon H and threshold: share of episodes with any step past it in their first H steps,
    mean number of such steps (the sparse return), and quantiles of the furthest x of the first H steps.
    An episode that terminated before H counts with the steps it had."""
    out = {}
    for h in horizons:
        prefixes = [x[:h] for x in trajectories]
        furthest = np.array([x.max() for x in prefixes])
        row = {"furthest_x": {f"q{int(q * 100)}": float(np.quantile(furthest, q)) for q in QUANTILES}, "thresholds": {}}
        for thr in thresholds:
            returns = np.array([(x > thr).sum() for x in prefixes], dtype=float)
            row["thresholds"][f"{thr:g}"] = {"share_rewarded": float((returns > 0).mean()),
                                             "mean_return": float(returns.mean()), "episodes_rewarded": int((returns > 0).sum())}
        out[str(h)] = row
    return out


def table(rec: dict) -> str:
    """The markdown table of one record: a row per rule and horizon."""
    st = rec["settings"]
    thresholds = [f"{t:g}" for t in st["thresholds"]]
    lines = ["| actions | horizon (steps) | simulated s | " + " | ".join(f"episodes past x = {t}" for t in thresholds)
             + " | furthest x: median | p90 | p99 | max |",
             "| --- |" + " --- |" * (4 + len(thresholds) + 2)]
    for rule in st["rules"]:
        for h, row in rec["results"][rule].items():
            cells = []
            for t in thresholds:
                cell = row["thresholds"][t]
                cells.append(f"{cell['episodes_rewarded']} / {st['episodes']} ({100 * cell['share_rewarded']:.1f}%)")
            q = row["furthest_x"]
            lines.append(f"| {rule.replace('_', ' ')} | {h} | {int(h) * rec['dt']:g} | " + " | ".join(cells)
                         + f" | {q['q50']:.2f} | {q['q90']:.2f} | {q['q99']:.2f} | {q['q100']:.2f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> list[dict]:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--tasks", nargs="+", default=["SparseHalfCheetah-v5"])
    p.add_argument("--episodes", type=int, default=300, help="full-length episodes per action rule")
    p.add_argument("--horizons", type=int, nargs="+", default=[100, 200, 500, 1000])
    p.add_argument("--thresholds", type=float, nargs="+", default=[5.0, 10.0, 20.0])
    p.add_argument("--rules", nargs="+", choices=RULES, default=list(RULES))
    p.add_argument("--init-log-std", type=float, default=0.0, help="log std of the initial policy's actions")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args(argv)
    import gymnasium

    import curiosity_rl.envs  # noqa: F401  (registers the Sparse<Task>-v5 ids)

    records = []
    for task in args.tasks:
        t0 = time.perf_counter()
        env = gymnasium.make(task, max_episode_steps=max(args.horizons))
        dt = float(env.unwrapped.dt)
        results = {}
        for r, rule in enumerate(args.rules):
            rng = np.random.default_rng([args.seed, r])
            trajectories = [episode_x(env, rule, rng, seed=args.seed * 100_000 + i, std=math.exp(args.init_log_std))
                            for i in range(args.episodes)]
            results[rule] = summarize(trajectories, sorted(args.horizons), args.thresholds)
        env.close()
        now = _dt.datetime.now()
        rec = {
            "date": now.isoformat(timespec="seconds"), "git_commit": git_commit(),
            "command": " ".join(["python -m benchmarks.sparse_reach", *(sys.argv[1:] if argv is None else argv)]),
            "machine": machine(), "task": task, "dt": dt,
            "settings": {"episodes": args.episodes, "horizons": sorted(args.horizons), "thresholds": args.thresholds,
                         "rules": args.rules, "init_log_std": args.init_log_std, "seed": args.seed},
            "results": results, "seconds": round(time.perf_counter() - t0, 1),
        }
        rec["table"] = table(rec)
        print(f"{task} ({rec['seconds']} s)\n{rec['table']}\n")
        write_dated_result(args.out, f"sparse_reach_{task}", rec, now)
        records.append(rec)
    return records


if __name__ == "__main__":
    main()
