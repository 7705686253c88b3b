"""Learning benchmark: final deterministic return after N frames, per (config, seed).

    python -m benchmarks.learning --configs trpo_hopper trpo_walker trpo_halfcheetah --seeds 0 1 2
    python -m benchmarks.learning --tag 1M_final --seeds 0 1 2 3 4 --set eval.final_episodes=10 \\
        --configs trpo_hopper dual_hopper                       # the runs of dual_final's tables
    python -m benchmarks.learning --tag sparse_ar4_3M --frames 3000000 --seeds 0 1 --set eval.final_episodes=10 \\
        --configs sparse/dual_cartpole_ar4                      # a config in a subfolder of configs/

This is the repository's one multi-seed runner: each (config, seed) is a one-trial sweep of
:mod:`curiosity_rl.experiments.sweep` (``scripts/sweep.py``: a Ray task running a ``scripts/train.py``
process; local with ``--num-cpus`` CPUs, or ``--address`` of a cluster), with run directories
``runs/bench/<tag>/<config>/<algorithm>_<env>_s<seed>/``. What this script adds to a sweep is the
benchmark record: when a run has finished, its summary, its evaluation curve from metrics.csv, the
config it resolved and the overrides it was given are written to
``benchmarks/results/learning/<tag>/<config>_s<seed>.json``, the files every table script reads,
each as soon as its run ends. A (config, seed) whose record exists is not run again; rerunning the
same command resumes the interrupted runs from their checkpoints (the sweep's rule), so it is safe
to restart. Runs go one after another, config by config, seed by seed (run several commands side
by side for parallel runs). Needs ``pip install -e .[experiments]`` (Ray).
"""
from __future__ import annotations

import argparse
import csv
import datetime as dt
import json
import os
import platform
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from benchmarks.common import CONFIGS, LEARNING, ROOT, ConfigError, cpu_model, git_commit  # noqa: E402

RUNS = ROOT / "runs" / "bench"


def eval_curve(run_dir: Path) -> list[dict]:
    """The evaluation rows of a run's metrics.csv; with ``eval.average_decay`` also the policy
    average's return on the same starting states (``eval_return_avg``)."""
    with open(run_dir / "metrics.csv", newline="") as f:
        return [
            {"frames": int(r["frames"]), "eval_return": float(r["eval_return"]), "wall_time_s": float(r["wall_time_s"]),
             **({"eval_return_avg": float(r["eval_return_avg"])} if r.get("eval_return_avg") else {})}
            for r in csv.DictReader(f)
            if r["eval_return"]
        ]


def record(name: str, overrides: list[str], run_dir: Path) -> dict:
    """The benchmark record of a finished run directory."""
    import torch
    import torchrl
    import yaml

    from curiosity_rl.training.config import config_from_dict, config_to_dict

    resolved = config_to_dict(config_from_dict(yaml.safe_load((run_dir / "config.yaml").read_text()) or {}))
    return {
        "config": name,
        "overrides": list(overrides),
        "resolved_config": resolved,
        "summary": json.loads((run_dir / "summary.json").read_text()),
        "eval_curve": eval_curve(run_dir),
        "date": dt.date.today().isoformat(),
        "git_commit": git_commit(),
        "machine": {"cpu_model": cpu_model(), "cpus": os.cpu_count(), "platform": platform.platform(),
                    "python": platform.python_version(),
                    "torch": torch.__version__, "torchrl": torchrl.__version__},
    }


def run(configs: list[str], seeds: list[int], frames: int, tag: str, overrides: list[str],
        results: Path | None = None, runs: Path | None = None, address: str | None = None,
        num_cpus: int | None = None, print_fn=print) -> int:
    """Run every missing (config, seed) and write its record; 0 when all finished, 1 if some failed."""
    from curiosity_rl.experiments.sweep import run_sweep

    results = (results or LEARNING) / tag
    runs = (runs or RUNS) / tag
    results.mkdir(parents=True, exist_ok=True)
    failed = 0
    for name in configs:
        stem = Path(name).name  # configs in subfolders (sparse/dual_cartpole) keep flat names
        todo = [s for s in seeds if not (results / f"{stem}_s{s}.json").exists()]
        for seed in sorted(set(seeds) - set(todo)):
            print_fn(f"skip {stem}_s{seed} (done)")
        if not todo:
            continue
        for seed in todo:  # one sweep per seed, so that each record is written as its run ends
            (trial,) = run_sweep(str(CONFIGS / f"{name}.yaml"), [], [seed], runs / stem,
                                 fixed=[f"collector.total_frames={frames}", *overrides], address=address,
                                 num_cpus=num_cpus, print_fn=print_fn)
            if trial.status == "failed":
                failed += 1
                continue
            rec = record(name, overrides, Path(trial.run_dir))
            (results / f"{stem}_s{seed}.json").write_text(json.dumps(rec, indent=1) + "\n")
            summary = rec["summary"]
            print_fn(f"done {stem} seed {seed}: return {summary['final_eval_return_mean']:.1f} "
                     f"({summary['fps']} frames/s)")
    return 1 if failed else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--configs", nargs="+", required=True,
                        help="config names in configs/ (without .yaml; sparse/<name> for configs/sparse/)")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--frames", type=int, default=1_000_000)
    parser.add_argument("--tag", default="1M", help="results subfolder")
    parser.add_argument("--set", nargs="*", default=[], metavar="key=value", help="extra config overrides")
    parser.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local Ray instance (default: all)")
    parser.add_argument("--address", default=None, help="join a running Ray cluster (HOST:PORT or 'auto')")
    parser.add_argument("--results-dir", type=Path, default=LEARNING, help="default benchmarks/results/learning")
    parser.add_argument("--runs-dir", type=Path, default=RUNS, help="default runs/bench")
    args = parser.parse_args(argv)
    missing = [name for name in args.configs if not (CONFIGS / f"{name}.yaml").is_file()]
    if missing:
        parser.error(f"--configs: no configs/{missing[0]}.yaml")
    try:
        return run(args.configs, args.seeds, args.frames, args.tag, args.set, args.results_dir, args.runs_dir,
                   args.address, args.num_cpus, print_fn=lambda s: print(s, flush=True))
    except (ValueError, ConfigError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
