#!/usr/bin/env python
"""Issue 16 screening table: each Dual TRPO mechanism against TRPO and the report's Dual TRPO.

    python benchmarks/dual_screen.py [--task hopper] [--out benchmarks/results/dual_screen_hopper.md]

Reads the per-run JSON of benchmarks/learning.py: TRPO and the report's Dual TRPO from
``results/learning/1M/`` (``trpo_<task>``, ``dual_<task>``), the mechanisms from
``results/learning/1M_screen/`` (``dual_<task>_<mechanism>``, configs/screen/) and the earlier
ablations (``1M_dual_beta0``, ``1M_dual_isclip1``, ``1M_dual_actorsync``). Per variant and
seed it reports the final deterministic return (5 episodes, the report's metric) and, since a
single evaluation of a Hopper policy swings by thousands, the mean of the last five
evaluations (the last 250k frames); then the mean over seeds and its ratio to TRPO's.
Variants are compared on the seeds they share with TRPO.
"""
from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LEARNING = ROOT / "benchmarks" / "results" / "learning"
ABLATIONS = {"beta0": "1M_dual_beta0", "isclip1": "1M_dual_isclip1", "actorsync": "1M_dual_actorsync"}


def runs(folder: Path, stem: str) -> dict[int, dict]:
    out = {}
    for path in sorted(folder.glob(f"{stem}_s*.json")):
        seed = path.stem.rsplit("_s", 1)[1]
        # "dual_hopper_s*" also globs "dual_hopper_synckl_s0": keep the stem's own runs only
        if seed.isdigit() and path.stem == f"{stem}_s{seed}":
            out[int(seed)] = json.loads(path.read_text())
    return out


def scores(record: dict, last: int = 5) -> tuple[float, float]:
    curve = [p["eval_return"] for p in record["eval_curve"]]
    return record["summary"]["final_eval_return_mean"], statistics.mean(curve[-last:])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="hopper")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    variants = {"TRPO": runs(LEARNING / "1M", f"trpo_{args.task}"),
                "Dual TRPO (report)": runs(LEARNING / "1M", f"dual_{args.task}")}
    for name, tag in ABLATIONS.items():
        variants[f"Dual {name}"] = runs(LEARNING / tag, f"dual_{args.task}")
    for path in sorted((LEARNING / "1M_screen").glob(f"dual_{args.task}_*_s*.json")):
        mechanism = path.stem[len(f"dual_{args.task}_"):].rsplit("_s", 1)[0]
        found = runs(LEARNING / "1M_screen", f"dual_{args.task}_{mechanism}")
        variants[f"Dual {mechanism}"] = {**variants.get(f"Dual {mechanism}", {}), **found}
    trpo = variants["TRPO"]
    lines = [f"| variant ({args.task}, 1M frames) | seeds | final return per seed | mean final | vs TRPO "
             "| mean of last 5 evals per seed | mean last-5 | vs TRPO |", "|---|---|---|---|---|---|---|---|"]
    for name, by_seed in variants.items():
        seeds = sorted(set(by_seed) & set(trpo))
        if not seeds:
            continue
        final = [scores(by_seed[s])[0] for s in seeds]
        last5 = [scores(by_seed[s])[1] for s in seeds]
        ref_final = statistics.mean(scores(trpo[s])[0] for s in seeds)
        ref_last5 = statistics.mean(scores(trpo[s])[1] for s in seeds)
        lines.append(
            f"| {name} | {','.join(map(str, seeds))} | {', '.join(f'{v:.0f}' for v in final)} | "
            f"{statistics.mean(final):.0f} | {statistics.mean(final) / ref_final - 1:+.0%} | "
            f"{', '.join(f'{v:.0f}' for v in last5)} | {statistics.mean(last5):.0f} | "
            f"{statistics.mean(last5) / ref_last5 - 1:+.0%} |")
    table = "\n".join(lines)
    print(table)
    if args.out:
        args.out.write_text(table + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
