#!/usr/bin/env python
"""Learning benchmark: final deterministic return after N frames, per (config, seed).

    python benchmarks/learning.py --configs trpo_hopper trpo_walker trpo_halfcheetah --seeds 0 1 2
    python benchmarks/learning.py --configs trpo_hopper dual_hopper --seeds 0 --frames 200000

Each (config, seed) is one `curiosity_rl.training.loop.train` run with run directory
`runs/bench/<tag>/<config>_s<seed>`; its summary plus the eval curve from metrics.csv is
written to `benchmarks/results/learning/<tag>/<config>_s<seed>.json` as soon as the run
ends. Rerunning the same command skips finished runs and resumes interrupted ones from
their checkpoint, so it is safe to start in the background with nohup and restart.
Runs go one after another within one invocation. Several invocations may share a queue
(e.g. two `bash benchmarks/run_all.sh` side by side on a 2-core machine): a run being
trained holds `runs/bench/<tag>/<run>.lock` (its PID), which the others skip; a lock whose
process is gone is taken over.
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
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import torch  # noqa: E402
import torchrl  # noqa: E402

from curiosity_rl.training.config import config_to_dict, load_config  # noqa: E402
from curiosity_rl.training.loop import CHECKPOINT, train  # noqa: E402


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


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def acquire(lock: Path) -> bool:
    """Take ``lock`` for this process (atomic create); False if a live process holds it."""
    lock.parent.mkdir(parents=True, exist_ok=True)
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                holder = int(lock.read_text().strip() or 0)
            except (OSError, ValueError):
                holder = 0
            if holder and _alive(holder):
                return False
            lock.unlink(missing_ok=True)  # stale: its process died
            continue
        with os.fdopen(fd, "w") as f:
            f.write(str(os.getpid()))
        return True
    return False


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--configs", nargs="+", required=True, help="config names in configs/ (without .yaml)")
    parser.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    parser.add_argument("--frames", type=int, default=1_000_000)
    parser.add_argument("--tag", default="1M", help="results subfolder")
    parser.add_argument("--set", nargs="*", default=[], metavar="key=value", help="extra config overrides")
    args = parser.parse_args()

    results = ROOT / "benchmarks" / "results" / "learning" / args.tag
    results.mkdir(parents=True, exist_ok=True)
    # seeds outermost: a partial benchmark still has every config side by side
    for seed in args.seeds:
        for name in args.configs:
            stem = f"{Path(name).name}_s{seed}"  # configs in subfolders (sparse/dual_cartpole) keep flat names
            out = results / f"{stem}.json"
            if out.exists():
                print(f"skip {out.name} (done)", flush=True)
                continue
            run_dir = ROOT / "runs" / "bench" / args.tag / stem
            lock = run_dir.with_name(stem + ".lock")
            if not acquire(lock):
                print(f"skip {stem} (being trained by another process)", flush=True)
                continue
            try:
                if out.exists():  # finished by another process while we were busy
                    continue
                run_one(args, name, seed, run_dir, out)
            finally:
                lock.unlink(missing_ok=True)
    return 0


def run_one(args, name: str, seed: int, run_dir: Path, out: Path) -> None:
    """One (config, seed): train (or resume) and write its JSON record."""
    cfg = load_config(str(ROOT / "configs" / f"{name}.yaml"), [
        f"seed={seed}", f"collector.total_frames={args.frames}", f"output_dir={run_dir}",
        "logger.progress_bar=false", *args.set,
    ])
    resume = (run_dir / CHECKPOINT).exists()
    print(f"{'resume' if resume else 'start'} {name} seed {seed} ({args.frames} frames)", flush=True)
    summary = train(cfg, resume=resume).summary
    record = {
        "config": name,
        "overrides": args.set,
        "resolved_config": config_to_dict(cfg),
        "summary": summary,
        "eval_curve": eval_curve(run_dir),
        "date": dt.date.today().isoformat(),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version(),
                    "torch": torch.__version__, "torchrl": torchrl.__version__},
    }
    out.write_text(json.dumps(record, indent=1) + "\n")
    print(f"done {name} seed {seed}: return {summary['final_eval_return_mean']:.1f} "
          f"({summary['fps']} frames/s)", flush=True)


if __name__ == "__main__":
    sys.exit(main())
