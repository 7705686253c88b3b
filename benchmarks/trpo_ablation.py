"""TRPO ablations: which of configs/base.yaml's generic defaults decide our TRPO at 100k and 1M.

    python -m benchmarks.trpo_ablation                       # every candidate, HalfCheetah + Walker2d, seeds 0-4
    python -m benchmarks.trpo_ablation --candidates base lmbda095 --tasks Hopper-v5
    python -m benchmarks.trpo_ablation --table               # only (re)write the table
    python -m benchmarks.trpo_ablation --budget 1M --table   # the 1M table (the zoo's differences, one per row)

At 1M (``CANDIDATES_1M``) the candidates are what rl-baselines3-zoo's tuned TRPO (``peers.py``
``ZOO``) does differently from configs/base.yaml as it is now (λ 0.95), one group each, plus all
of them at once (``zoo``): the 1M goal asks for the best published TRPO figure, which our
generic defaults miss by 21-30% (the 5-seed TRPO means of benchmarks/results/dual_final.md, runs
``benchmarks/results/learning/1M_final/trpo_*``; the published figures:
benchmarks/results/trpo_goals.md).

Each candidate is configs/base.yaml's TRPO (the generic defaults, only ``env.name``
changed, the protocol of ``python -m benchmarks.peers``: 100,352 frames, 10 deterministic evaluation
episodes of the final policy, nothing in between; ``BASE_OVERRIDES`` pins base.yaml as it was
when round 1 ran) with ONE group of keys changed. Every
candidate runs through ``scripts/sweep.py`` (one sweep per candidate, the grid = the tasks x
seeds; ``--num-cpus 1`` by default so a 1M benchmark can share the machine). A rerun skips
finished trials (sweep.py's rule). Each trial's ``summary.json`` is copied, with the
candidate's overrides, to ``benchmarks/results/trpo_ablation/<tag>/<candidate>_<task>_s<seed>.json``;
the table (median over seeds of each run's 10-episode mean, the ratio to ``base`` on the same
seeds, and sb3-contrib's median from ``benchmarks/results/peers/<tag>/`` when it is there)
goes to ``benchmarks/results/trpo_ablation/<tag>/table.md``.
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

from benchmarks.common import ROOT
from curiosity_rl.training.atomic import atomic_write_text

CONFIG = ROOT / "configs" / "base.yaml"  # the generic defaults, not a task file (see peers.py)
BUDGETS = {"100k": 100352, "1M": 1_000_000}
TASKS = {"100k": ["HalfCheetah-v5", "Walker2d-v5"], "1M": ["Hopper-v5", "HalfCheetah-v5"]}
SEEDS = {"100k": [0, 1, 2, 3, 4], "1M": [0, 1, 2]}

# The base the candidates were measured against. 100k: configs/base.yaml as it was (lambda 0.98)
# when round 1 ran; lambda 0.95 became base.yaml's default from this benchmark. Pinned so a rerun
# reproduces (and skips) the recorded runs. 1M: base.yaml as it is.
BASE_OVERRIDES = {"100k": ["value.lmbda=0.98"], "1M": []}

# name -> (overrides, what it tests). One group of keys per candidate, on top of BASE_OVERRIDES.
CANDIDATES: dict[str, tuple[list[str], str]] = {
    "base": ([], "configs/base.yaml as it was (trpo_mpi's lambda 0.98)"),
    "lmbda095": (["value.lmbda=0.95"], "GAE lambda 0.95 (sb3, zoo) instead of 0.98"),
    "batch2048": (["collector.frames_per_batch=2048"], "2048 frames per batch (8 x 256-step segments)"),
    "envs16": (["env.num_envs=16"], "16 envs x 64-step segments (faster)"),
    "vepochs10": (["value.epochs=10"], "10 critic epochs instead of 5"),
    "std-0.5": (["model.init_log_std=-0.5"], "initial std exp(-0.5) = 0.61 instead of 1"),
    "nonorm": (["env.normalize_obs=false"], "no observation normalisation (sb3's default)"),
    "maxkl002": (["trpo.max_kl=0.02"], "trust region 0.02 instead of 0.01"),
    "rscale": (["env.normalize_reward=true"], "reward scaling (RunningRewardScale, Engstrom et al. 2020)"),
    # round 2: on top of lambda 0.95, round 1's clear winner
    "lmbda095_rscale": (["value.lmbda=0.95", "env.normalize_reward=true"], "lambda 0.95 + reward scaling"),
    "lmbda095_envs16": (["value.lmbda=0.95", "env.num_envs=16"], "lambda 0.95 + 16 envs x 64 steps (faster)"),
    "lmbda095_vepochs10": (["value.lmbda=0.95", "value.epochs=10"], "lambda 0.95 + 10 critic epochs"),
}
# 1M: rl-baselines3-zoo's tuned TRPO against base.yaml, one difference per row (peers.py ZOO)
_ZOO = {
    "critic20x128": (["value.epochs=20", "value.minibatch_size=128"],
                     "zoo critic fit: 20 epochs of minibatch 128 (ours 5 of 64)"),
    "cg25": (["trpo.cg_iters=25"], "zoo: 25 conjugate-gradient iterations (ours 10)"),
    "rscale": (["env.normalize_reward=true"], "zoo: reward scaling (VecNormalize; ours RunningRewardScale)"),
    "batch2x1024": (["env.num_envs=2", "collector.frames_per_batch=2048"],
                    "zoo: 2 envs x 1024-step segments per batch (ours 8 x 128)"),
    "maxkl004": (["trpo.max_kl=0.04"], "zoo's HalfCheetah trust region 0.04 (ours 0.01)"),
}
CANDIDATES_1M: dict[str, tuple[list[str], str]] = {
    "base": ([], "configs/base.yaml as it is (GAE lambda 0.95)"),
    **_ZOO,
    "zoo": ([o for name, (over, _) in _ZOO.items() if name != "maxkl004" for o in over],
            "every zoo difference but the HalfCheetah-only trust region"),
    # Tianshou's MuJoCo TRPO (the published HalfCheetah/Humanoid figures) starts from log std -0.5;
    # Andrychowicz et al. 2020 ("What Matters in On-Policy RL", sec. 3.2) found a lower initial std
    # better. Screened first against HalfCheetah's flips (benchmarks/results/gait_hc_flip_500k.json,
    # gait_hc_flip_500k_std-0.5.json; runs: benchmarks/results/learning/hc_flip_500k*/).
    "std-0.5": (["model.init_log_std=-0.5"], "initial std exp(-0.5) = 0.61 instead of 1 (Tianshou's TRPO)"),
    # Humanoid-v5's actions are bounded to +-0.4: at std 1 about 69% of the sampled actions are
    # clipped at the start (std 0.61: 51%; std 0.37: 28%). Screened on Humanoid only.
    "std-1": (["model.init_log_std=-1.0"], "initial std exp(-1) = 0.37, about Humanoid's action bound 0.4"),
    # sb3-contrib's TRPO averages its Gaussian KL over the action dimensions as well as the batch
    # (sb3 kl_divergence returns [batch, action_dim]; trpo.py takes .mean()), so its target_kl 0.01
    # is our max_kl (a KL summed over them) 0.01 x action_dim: 0.17 on Humanoid-v5's 17 (only half
    # of the equivalence, the damping scales too: see sb3kl17 below).
    "maxkl017": (["trpo.max_kl=0.17"], "sb3-contrib's effective trust region on Humanoid (0.01 per action dimension)"),
}
# sb3-contrib's KL is a mean over the action dimensions, and so is the Hessian its conjugate
# gradient inverts (damping 0.1 added to it). In our units (a KL summed over the d dimensions) that
# is max_kl 0.01 d AND cg_damping 0.1 d, exactly (the search direction is (H + 0.1 d I)^-1 g and the
# step scales to a summed KL of 0.01 d). maxkl017 scaled only the first, so its steps were
# larger than sb3-contrib's (its realized KL is ~0.046 summed: 0.0027 per dimension over its first 48
# updates, benchmarks/results/trpo_dynamics/table.md, Humanoid-v5 seed 3).
# Each "sb3kl<d>" row is meant for the task with d action dimensions.
_SB3KL_TASKS = {3: "Hopper", 6: "Walker2d, HalfCheetah", 8: "Ant", 17: "Humanoid"}  # d -> tasks
_SB3KL = {d: [f"trpo.max_kl={0.01 * d:.2f}", f"trpo.cg_damping={0.1 * d:.1f}"] for d in _SB3KL_TASKS}
CANDIDATES_1M.update({
    f"sb3kl{d}": (_SB3KL[d], f"sb3-contrib's trust region on {d} action dimensions ({tasks})")
    for d, tasks in _SB3KL_TASKS.items()
})
# The exact sb3-contrib zoo side on Humanoid-v5: every zoo difference and the per-dimension KL
# (sb3-contrib's zoo side gets 1103 on 5 seeds, our zoo row 450 on 3).
CANDIDATES_1M["zoo-sb3kl17"] = (CANDIDATES_1M["zoo"][0] + _SB3KL[17],
                                "every zoo difference and sb3-contrib's per-dimension KL (Humanoid)")
# Which zoo difference carries zoo-sb3kl17 on Humanoid (1070 on seed 0, sb3kl17 alone 631): one each.
CANDIDATES_1M.update({
    f"sb3kl17-{name}": (_SB3KL[17] + _ZOO[name][0], f"sb3kl17 + {_ZOO[name][1]}")
    for name in ("critic20x128", "rscale", "batch2x1024", "cg25")
})
# Hopper-v5: trpo_hopper.yaml's critic fit with reward scaling, the zoo's two Hopper gains together
# (each alone: the rscale and critic20x128 rows of benchmarks/results/trpo_ablation/1M/table.md,
# Hopper-v5).
CANDIDATES_1M["critic20x128-rscale"] = (_ZOO["critic20x128"][0] + _ZOO["rscale"][0],
                                        "Hopper's shipped critic fit + reward scaling (trpo_hopper.yaml + rscale)")
# HalfCheetah's and Ant's shipped configs start from std 0.61 (trpo_halfcheetah.yaml, trpo_ant.yaml):
# the per-dimension trust region on top of it.
CANDIDATES_1M.update({
    f"std-0.5-sb3kl{d}": (CANDIDATES_1M["std-0.5"][0] + _SB3KL[d], f"std 0.61 + sb3kl{d} ({task})")
    for d, task in ((6, "HalfCheetah"), (8, "Ant"))
})


def candidates(budget: str) -> dict[str, tuple[list[str], str]]:
    return CANDIDATES_1M if budget == "1M" else CANDIDATES


def sweep_dir(runs: Path, tag: str, name: str) -> Path:
    return runs / tag / name


def seed_args(seeds: list[int]) -> list[str]:
    """sweep.py's arguments for exactly ``seeds``: its ``--seeds`` reads a lone number as a *count*
    (``--seeds 2`` = seeds 0 and 1), so one seed goes as a count of 1 from an offset."""
    if len(seeds) == 1:
        return ["--seeds", "1", "--seed-offset", str(seeds[0])]
    return ["--seeds", ",".join(map(str, seeds))]


def sweep_command(name: str, tasks: list[str], seeds: list[int], tag: str, runs: Path, num_cpus: int) -> list[str]:
    overrides, _ = candidates(tag)[name]
    frames = BUDGETS[tag]
    return [sys.executable, str(ROOT / "scripts" / "sweep.py"), "--config", str(CONFIG),
            "--grid", "env.name=" + ",".join(tasks), *seed_args(seeds),
            "--set", f"collector.total_frames={frames}", "eval.episodes=10", f"eval.every_frames={frames}",
            *BASE_OVERRIDES[tag], *overrides, "--out", str(sweep_dir(runs, tag, name)), "--num-cpus", str(num_cpus)]


def run_candidate(name: str, tasks: list[str], seeds: list[int], runs: Path, tag: str, num_cpus: int) -> int:
    cmd = sweep_command(name, tasks, seeds, tag, runs, num_cpus)
    print("$", " ".join(cmd), flush=True)
    return subprocess.call(cmd, cwd=ROOT)


def collect(name: str, runs: Path, tag: str, results: Path) -> int:
    """Copy each finished trial's summary (plus the candidate's overrides) to results/."""
    n = 0
    for summary in sorted(sweep_dir(runs, tag, name).glob("*/summary.json")):
        s = json.loads(summary.read_text())
        record = {"candidate": name, "overrides": candidates(tag)[name][0], "task": s["env"],
                  "seed": int(s["seed"]), "frames": int(s["frames"]),
                  "final_return": float(s["final_eval_return_mean"]),
                  "final_returns": s["final_eval_returns"], "wall_time_s": s["wall_time_s"],
                  "fps": s["fps"], "run_dir": str(summary.parent.relative_to(ROOT))}
        atomic_write_text(results / f"{name}_{s['env']}_s{s['seed']}.json", json.dumps(record, indent=2) + "\n")
        n += 1
    return n


def load(results: Path) -> dict[tuple[str, str], dict[int, float]]:
    out: dict[tuple[str, str], dict[int, float]] = {}
    for path in results.glob("*.json"):
        r = json.loads(path.read_text())
        out.setdefault((r["candidate"], r["task"]), {})[r["seed"]] = r["final_return"]
    return out


def sb3_scores(tag: str, task: str) -> dict[int, float]:
    out = {}
    for path in (ROOT / "benchmarks" / "results" / "peers" / tag).glob(f"sb3_{task}_s*.json"):
        r = json.loads(path.read_text())
        out[int(r["seed"])] = float(r["eval_return_mean"])
    return out


def table(results: Path, tag: str) -> str:
    scores = load(results)
    tasks = sorted({t for _, t in scores})
    lines = [f"Our TRPO at {tag} ({BUDGETS[tag]:,} frames), one group of configs/base.yaml's keys changed per row; "
             "score = mean of 10 deterministic episodes of the final policy; median over seeds "
             "(per-seed scores in brackets); ratio = median of this row / median of `base` on the same seeds.", ""]
    for task in tasks:
        sb3 = sb3_scores(tag, task)
        lines += [f"### {task}", "", "| candidate | overrides | seeds | median | mean | vs base | per seed |",
                  "| --- | --- | --- | --- | --- | --- | --- |"]
        base = scores.get(("base", task), {})
        for name in candidates(tag):
            got = scores.get((name, task))
            if not got:
                continue
            seeds = sorted(got)
            med = statistics.median(got[s] for s in seeds)
            common = [s for s in seeds if s in base]
            ratio = "—"
            if common and name != "base":
                b = statistics.median(base[s] for s in common)
                m = statistics.median(got[s] for s in common)
                ratio = f"{m / b:.2f}" if b > 0 else f"{m:.0f} vs {b:.0f}"
            lines.append(f"| {name} | {' '.join(candidates(tag)[name][0]) or '—'} | {','.join(map(str, seeds))} | "
                         f"{med:.0f} | {statistics.mean(got.values()):.0f} | {ratio} | "
                         f"{', '.join(f'{got[s]:.0f}' for s in seeds)} |")
        if sb3:
            seeds = sorted(sb3)
            lines.append(f"| sb3-contrib defaults | (peers.py) | {','.join(map(str, seeds))} | "
                         f"{statistics.median(sb3.values()):.0f} | {statistics.mean(sb3.values()):.0f} | — | "
                         f"{', '.join(f'{sb3[s]:.0f}' for s in seeds)} |")
        lines.append("")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--budget", choices=sorted(BUDGETS), default="100k")
    p.add_argument("--candidates", nargs="+", help="default: every candidate of the budget")
    p.add_argument("--tasks", nargs="+", help="default: HalfCheetah + Walker2d (100k), Hopper + HalfCheetah (1M)")
    p.add_argument("--seeds", nargs="+", type=int, help="default: 0-4 (100k), 0-2 (1M)")
    p.add_argument("--num-cpus", type=int, default=1)
    p.add_argument("--runs-dir", type=Path, default=ROOT / "runs" / "trpo_ablation")
    p.add_argument("--table", action="store_true", help="only (re)write the table")
    a = p.parse_args(argv)
    known = candidates(a.budget)
    unknown = sorted(set(a.candidates or []) - set(known))
    if unknown:
        p.error(f"--candidates: {', '.join(unknown)} not a {a.budget} candidate (choose from {', '.join(known)})")
    a.candidates, a.tasks = a.candidates or list(known), a.tasks or TASKS[a.budget]
    a.seeds = a.seeds if a.seeds is not None else SEEDS[a.budget]
    results = ROOT / "benchmarks" / "results" / "trpo_ablation" / a.budget
    results.mkdir(parents=True, exist_ok=True)
    rc = 0
    if not a.table:
        for name in a.candidates:
            rc |= run_candidate(name, a.tasks, a.seeds, a.runs_dir, a.budget, a.num_cpus)
            collect(name, a.runs_dir, a.budget, results)
    for name in known:
        collect(name, a.runs_dir, a.budget, results)
    text = table(results, a.budget)
    atomic_write_text(results / "table.md", text + "\n")
    print(text)
    return rc


if __name__ == "__main__":
    sys.exit(main())
