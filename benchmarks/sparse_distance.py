"""What a sparse locomotion run's final policy does: how far the torso goes, per episode.

    python -m benchmarks.sparse_distance --runs-dir runs/bench/<tag> --tag <tag>

For every run directory under ``--runs-dir`` (``benchmarks.learning``'s layout:
``<runs-dir>/<config>/<algorithm>_<task>_s<seed>/``) whose task is a ``Sparse<Task>-v5``
(:mod:`curiosity_rl.envs.sparse`), the final policy (``checkpoints/last.pt``; Dual TRPO's target
policy) runs ``--episodes`` deterministic episodes, episode ``i`` on the run's own evaluation env
seeded ``seed + 1,000,000 + i``, and the torso's x (the observation's first value, un-normalised) is
read after every step. Reported per run: the sparse
return, the x at the episode's end, the furthest x, and the share of steps past the run's threshold
(``env.sparse_threshold``, default VIME's 5): the distance the return stands for.

Writes ``benchmarks/results/sparse_distance_<tag>.json`` (command, commit, CPU model).
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import statistics
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from benchmarks.common import RESULTS, git_commit, machine  # noqa: E402


def run_distances(run_dir: Path, episodes: int) -> dict:
    """Per-episode return, final x, furthest x and share of steps past the threshold of one run's final policy."""
    from curiosity_rl.envs.sparse import VIME_THRESHOLD
    from curiosity_rl.experiments.evaluate import load_run, rollout_raw, unnormalized
    from curiosity_rl.training.evaluation import EVAL_SEED_OFFSET

    run = load_run(run_dir)
    threshold = run.cfg.env.sparse_threshold or VIME_THRESHOLD
    limit = run.cfg.env.max_episode_steps or 1000
    out = {"config_env": run.cfg.env.name, "algorithm": run.cfg.algorithm, "seed": run.cfg.seed,
           "frames": run.frames, "threshold": threshold, "episode_steps": limit, "episodes": []}
    for i in range(episodes):
        td, _ = rollout_raw(run, max_steps=limit, seed=run.cfg.seed + EVAL_SEED_OFFSET + i)
        x = unnormalized(td["next", "observation"], run.obs_norm)[:, 0]
        out["episodes"].append({"return": float(td["next", "reward"].sum()), "final_x": float(x[-1]),
                                "furthest_x": float(x.max()), "steps": int(x.numel()),
                                "share_past": float((x > threshold).float().mean())})
    return out


def table(rec: dict) -> str:
    lines = ["| config | seed | frames | return (mean) | torso's final x (median) | furthest x (median) "
             "| steps past the threshold |", "| --- |" + " --- |" * 6]
    for run in rec["runs"]:
        eps = run["episodes"]
        lines.append(f"| `{run['config']}` | {run['seed']} | {run['frames']:,} "
                     f"| {statistics.mean(e['return'] for e in eps):.1f} "
                     f"| {statistics.median(e['final_x'] for e in eps):.1f} "
                     f"| {statistics.median(e['furthest_x'] for e in eps):.1f} "
                     f"| {100 * statistics.mean(e['share_past'] for e in eps):.0f}% (x > {run['threshold']:g}) |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> dict:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--runs-dir", type=Path, required=True, help="a benchmarks.learning tag's run directories")
    p.add_argument("--tag", required=True, help="names the result file")
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args(argv)
    runs = []
    for run_dir in sorted(args.runs_dir.glob("*/*_s*")):
        if not (run_dir / "checkpoints" / "last.pt").exists():
            continue
        config = yaml_env_name(run_dir)
        if not config.startswith("Sparse"):
            continue
        rec = run_distances(run_dir, args.episodes)
        rec["config"] = run_dir.parent.name
        runs.append(rec)
        print(f"{run_dir.parent.name} s{rec['seed']}: final x median "
              f"{statistics.median(e['final_x'] for e in rec['episodes']):.1f}", flush=True)
    now = _dt.datetime.now()
    result = {"date": now.isoformat(timespec="seconds"), "git_commit": git_commit(),
              "command": " ".join(["python -m benchmarks.sparse_distance", *(sys.argv[1:] if argv is None else argv)]),
              "machine": machine(), "tag": args.tag, "episodes": args.episodes, "runs": runs}
    result["table"] = table(result) if runs else "no sparse runs found"
    print(result["table"])
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f"sparse_distance_{args.tag}.json"
    path.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {path}")
    return result


def yaml_env_name(run_dir: Path) -> str:
    """``env.name`` of a run directory's config.yaml."""
    import yaml

    return str(((yaml.safe_load((run_dir / "config.yaml").read_text()) or {}).get("env") or {}).get("name", ""))


if __name__ == "__main__":
    main()
