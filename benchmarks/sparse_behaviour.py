#!/usr/bin/env python
"""What the final cartpole-swingup_sparse policies do: spin the pole, or balance it?

    python benchmarks/sparse_behaviour.py sparse_500k   # reads runs/bench/sparse_500k/*cartpole*
    python benchmarks/sparse_behaviour.py probe_dense_ar4 --score-on cartpole-swingup_sparse

``--score-on TASK`` rolls the policies out on another dm-control cartpole task with the same
observations: a policy trained on the dense ``cartpole-swingup`` reward, scored by the sparse
one, says how much of the 600 threshold a policy that learned with full reward shaping reaches.

dm-control's sparse reward is 1 only while cos(pole angle) > 0.995 *and* |cart x| < 0.25.
For each finished run, the final (target) policy is rolled out for one 1000-step episode,
deterministically and sampling its actions, from the same start; the observation
normalisation is undone and we report the return, the share of steps with the pole above
horizontal (cos > 0) and near the top (cos > 0.9), the largest |angular velocity| (rad/s)
and the largest |cart x| (the rail ends are near ±2). A policy that spins the pole passes
the top often, fast, and rarely scores; one that balances stays at the top.
Per-run figures go to ``benchmarks/results/sparse_behaviour_<tag>.json``.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from torchrl.envs.utils import ExplorationType  # noqa: E402

from curiosity_rl.experiments.evaluate import load_run, rollout_raw  # noqa: E402


def rollout_stats(run, mode) -> dict:
    td, obs = rollout_raw(run, mode, max_steps=1000)
    x, cos, _sin, _xdot, omega = obs.unbind(-1)  # dm-control cartpole: position (x, cos, sin), velocity
    return {"return": float(td["next", "reward"].sum()), "above_horizontal": float((cos > 0).float().mean()),
            "near_top": float((cos > 0.9).float().mean()), "max_abs_omega": float(omega.abs().max()),
            "max_abs_x": float(x.abs().max())}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("tag")
    parser.add_argument("--score-on", metavar="TASK", default=None,
                        help="roll out on this dm-control cartpole task instead of the run's own")
    args = parser.parse_args()
    records = []
    for run_dir in sorted((ROOT / "runs" / "bench" / args.tag).glob("*cartpole*_s[0-9]*")):
        if not (run_dir / "summary.json").exists():
            continue
        run = load_run(run_dir)
        trained_on = run.cfg.env.name
        if args.score_on:
            run = dataclasses.replace(run, cfg=dataclasses.replace(
                run.cfg, env=dataclasses.replace(run.cfg.env, name=args.score_on)))
        rec = {"run": run_dir.name, "algorithm": run.cfg.algorithm, "seed": run.cfg.seed,
               "trained_on": trained_on, "scored_on": run.cfg.env.name,
               "action_repeat": run.cfg.env.action_repeat}
        for label, mode in (("deterministic", ExplorationType.DETERMINISTIC), ("sampled", ExplorationType.RANDOM)):
            rec[label] = rollout_stats(run, mode)
        records.append(rec)
    suffix = f"_on_{args.score_on}" if args.score_on else ""
    out = ROOT / "benchmarks" / "results" / f"sparse_behaviour_{args.tag}{suffix}.json"
    out.write_text(json.dumps(records, indent=1) + "\n")
    print("| run | mode | return | pole above horizontal | near the top (cos > 0.9) | max abs angular velocity (rad/s) | max abs cart x |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for r in records:
        for label in ("deterministic", "sampled"):
            s = r[label]
            print(f"| {r['run']} | {label} | {s['return']:.0f} | {s['above_horizontal']:.2f} | {s['near_top']:.3f} | "
                  f"{s['max_abs_omega']:.1f} | {s['max_abs_x']:.2f} |")
    print(f"wrote {out.relative_to(ROOT)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
