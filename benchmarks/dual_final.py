"""The dense benchmark: TRPO against the shipped Dual TRPO, task by task, and the goal.

    python -m benchmarks.dual_final --shipped --out benchmarks/results/dual_final_shipped.md  # README's table
    python -m benchmarks.dual_final [--tag 1M_final] [--screen-tag 1M_final_screen] [--out benchmarks/results/dual_final.md]
    python -m benchmarks.dual_final --candidate klpen --out benchmarks/results/dual_final_klpen.md

Reads, never runs. Reads the per-run JSON of ``python -m benchmarks.learning --tag 1M_final``
(``trpo_<task>_s<seed>`` and ``dual_<task>_s<seed>``) and, per task, compares the two on the seeds
both have finished:

* the final deterministic return (``eval.final_episodes`` = 10 episodes) per seed, its mean, and
  Dual's mean against TRPO's (the goal: >= TRPO's - 5% on every task);
* the mean of each seed's last five evaluations (the last 250k frames), because one evaluation
  of a Hopper policy swings by thousands;
* the aggregate: the interquartile mean (IQM) of the final returns, each divided by TRPO's mean
  final return on its task (so TRPO's own IQM is near 1), with a 95% stratified-bootstrap CI
  (rliable, as ``scripts/report.py``; the goal: Dual's IQM >= TRPO's). Only seeds finished by
  both algorithms on every task enter it.

With ``--screen-tag``, each mechanism screened on these defaults (``dual_<task>_<mechanism>``: the
screen configs of then, whose settings each run's JSON records) gets a row under its task, against the same TRPO runs on the seeds it shares,
and a mechanism screened on every task its own aggregate line (``aggregate_screens`` in the JSON).

With ``--shipped``, each task's row comes from the runs that measured the *shipped* configs
(:data:`SHIPPED`: the tag and file stem of TRPO's and Dual TRPO's runs per task), so the goal is
judged on what a user gets. With ``--candidate NAME`` the TRPO rows are the runs the
candidates were screened against (:data:`CANDIDATE_TRPO`) and the Dual rows a candidate default's runs
(:data:`CANDIDATES`), e.g. ``--candidate klpen``.
"""
from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

import numpy as np

from benchmarks.common import LEARNING, emit, final, last5
from benchmarks.common import load_runs as load  # seed -> run JSON for <stem>_s<seed>.json
from curiosity_rl.experiments.report import _iqm_ci

TASKS = ("hopper", "walker", "halfcheetah", "humanoid")
TOLERANCE = 0.05  # the goal: Dual's mean final return >= TRPO's - 5%

# Where the runs of the shipped configs/{trpo,dual}_<task>.yaml are, per task: (tag, stem) of TRPO's
# and of Dual TRPO's. Dual's default sync_kl 0.01 ran as the ``synckl`` screen beside 1M_final's TRPO
# runs; HalfCheetah's pair ran on its own std 0.61 (1M_final_hcstd), Humanoid's TRPO on its own reward
# scaling and per-dimension KL (1M_final_humanoid), and Hopper's pair on its own critic fit
# (1M_final_hopper).
SHIPPED: dict[str, tuple[tuple[str, str], tuple[str, str]]] = {
    "hopper": (("1M_final_hopper", "trpo_hopper"), ("1M_final_hopper", "dual_hopper")),
    "walker": (("1M_final", "trpo_walker"), ("1M_final_screen", "dual_walker_synckl")),
    "halfcheetah": (("1M_final_hcstd", "trpo_halfcheetah"), ("1M_final_hcstd", "dual_halfcheetah")),
    "humanoid": (("1M_final_humanoid", "trpo_humanoid"), ("1M_final_screen", "dual_humanoid_synckl")),
}

# Shipped runs made before their config last changed: task -> (the side, the overrides that give the
# settings they ran with). configs/dual_humanoid.yaml took Humanoid's TRPO settings after its runs.
SHIPPED_BEFORE: dict[str, tuple[str, tuple[str, ...]]] = {
    "humanoid": ("dual", ("env.normalize_reward=false", "trpo.kl_per_action_dim=false")),
}

# The TRPO runs every candidate below was screened against (the shipped TRPO of 2026-12-15 to 2026-12-17):
# a candidate's Dual runs were made on the task configs of those dates, so they keep that baseline when a
# task's shipped TRPO config changes (a task's own config, such as Hopper's critic fit).
CANDIDATE_TRPO: dict[str, tuple[str, str]] = {
    "hopper": ("1M_final", "trpo_hopper"),
    "walker": ("1M_final", "trpo_walker"),
    "halfcheetah": ("1M_final_hcstd", "trpo_halfcheetah"),
    "humanoid": ("1M_final", "trpo_humanoid"),
}

# Candidate Dual defaults: name -> task -> (tag, stem) of the candidate's Dual runs, judged
# against CANDIDATE_TRPO's runs with ``--candidate NAME`` (tasks without runs yet are left out).
# Walker2d's are the bonus-robustness grid's beta 0.1 runs (dual_beta.py CANDIDATES): same settings.
CANDIDATES: dict[str, dict[str, tuple[str, str]]] = {
    "klpen": {"hopper": ("1M_final_klpen", "dual_hopper"), "walker": ("1M_beta0.1_klpen", "dual_walker"),
              "halfcheetah": ("1M_final_klpen", "dual_halfcheetah"), "humanoid": ("1M_final_klpen", "dual_humanoid")},
    # the penalty with an adapted lambda (dual.behavior_kl_coef=1.0 dual.behavior_kl_target=0.004),
    # screened first on Humanoid-v5, where klpen's fixed lambda missed the dense goal. klada0 is the first form,
    # which measured KL(mu || pi) after pi's step too (its lambda sat at 3-1e4; replaced, kept as a record);
    # klada measures it right after mu's step, against the pi the penalty used (the code at 878b42c).
    "klada0": {"humanoid": ("1M_screen_klada", "dual_humanoid")},
    # its first dense screen (seeds 0-2) on Hopper-v5 and HalfCheetah-v5; Walker2d's are its beta grid's
    # beta 0.1 runs
    "klada": {"hopper": ("1M_final_klada", "dual_hopper"), "walker": ("1M_beta0.1_klada", "dual_walker"),
              "halfcheetah": ("1M_final_klada", "dual_halfcheetah"), "humanoid": ("1M_screen_klada2", "dual_humanoid")},
    # the bonus annealed linearly to 0 by 500k frames (novelty.beta_decay_frames 500000); Hopper's are tag
    # 1M_final_screen's (dual_hopper.yaml with base.yaml's critic fit, seeds 0-4), Walker2d's
    # its beta grid's beta 0.1 runs; HalfCheetah's and Humanoid's are tag 1M_final_decay (the shipped configs with
    # novelty.beta_decay_frames=500000). It misses the dense goal on Humanoid (-7.1%), IQM 1.07 against the shipped
    # Dual's 1.19: not a default
    "decay": {"hopper": ("1M_final_screen", "dual_hopper_decay"), "walker": ("1M_beta0.1_decay", "dual_walker"),
              "halfcheetah": ("1M_final_decay", "dual_halfcheetah"), "humanoid": ("1M_final_decay", "dual_humanoid")},
}


def candidate_sources(name: str) -> dict[str, tuple[tuple[str, str], tuple[str, str]]]:
    """``build``'s sources for candidate ``name``: CANDIDATE_TRPO's runs against the candidate's Dual."""
    return {task: (CANDIDATE_TRPO[task], dual) for task, dual in CANDIDATES[name].items()}


def iqm_ci(scores: np.ndarray, reps: int = 20_000, seed: int = 0) -> tuple[float, float, float]:
    """IQM and 95% stratified-bootstrap CI of ``scores`` (runs, tasks): scripts/report.py's estimator."""
    return _iqm_ci({"x": scores}, reps, seed)["x"]


def build(tag: str, reps: int = 20_000, screen_tag: str | None = None,
          sources: dict[str, tuple[tuple[str, str], tuple[str, str]]] | None = None) -> tuple[str, dict]:
    """The goal table of ``tag``'s ``trpo_<task>``/``dual_<task>`` runs, or, with ``sources``
    (task -> ((tag, stem) of TRPO, (tag, stem) of Dual), e.g. :data:`SHIPPED`), of those runs."""
    named = sources is not None
    if sources is None:
        sources = {task: ((tag, f"trpo_{task}"), (tag, f"dual_{task}")) for task in TASKS}
    lines = ["| task | seeds | TRPO final per seed | Dual final per seed | TRPO mean | Dual mean | Dual vs TRPO "
             "| goal (>= -5%) | last-5 TRPO | last-5 Dual | last-5 vs TRPO |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    result: dict = {"tag": tag, "sources": {t: [list(a), list(b)] for t, (a, b) in sources.items()}, "tasks": {}}
    screens = LEARNING / screen_tag if screen_tag else None
    # the runs each Dual variant ("" = the base runs of --tag) has, by task: the aggregate reuses them
    trpo_runs: dict[str, dict] = {}
    dual_runs: dict[str, dict[str, dict]] = {"": {}}
    for task in (t for t in TASKS if t in sources):
        (trpo_tag, trpo_stem), (dual_tag, dual_stem) = sources[task]
        trpo, dual = load(LEARNING / trpo_tag, trpo_stem), load(LEARNING / dual_tag, dual_stem)
        seeds = sorted(set(trpo) & set(dual))
        if not seeds:
            continue
        trpo_runs[task], dual_runs[""][task] = trpo, dual
        variants = [("", dual, seeds)]
        if screens is not None:
            for mechanism in sorted({p.stem[len(f"dual_{task}_"):].rsplit("_s", 1)[0]
                                     for p in screens.glob(f"dual_{task}_*_s*.json")}):
                found = load(screens, f"dual_{task}_{mechanism}")
                if set(found) & set(trpo):
                    variants.append((mechanism, found, sorted(set(found) & set(trpo))))
                    dual_runs.setdefault(mechanism, {})[task] = found
        for mechanism, runs, on in variants:
            t, d = [final(trpo[s]) for s in on], [final(runs[s]) for s in on]
            t5, d5 = [last5(trpo[s]) for s in on], [last5(runs[s]) for s in on]
            ratio = statistics.mean(d) / statistics.mean(t) - 1
            ratio5 = statistics.mean(d5) / statistics.mean(t5) - 1
            met = ratio >= -TOLERANCE
            entry = {"seeds": on, "trpo": t, "dual": d, "trpo_last5": t5, "dual_last5": d5, "ratio": ratio,
                     "ratio_last5": ratio5, "goal_met": met}
            if mechanism:
                result.setdefault("screens", {})[f"{task}_{mechanism}"] = entry
            else:
                result["tasks"][task] = entry
            name = task if not mechanism else f"{task}: {mechanism}"
            lines.append(
                f"| {name} | {','.join(map(str, on))} | {', '.join(f'{v:.0f}' for v in t)} | "
                f"{', '.join(f'{v:.0f}' for v in d)} | {statistics.mean(t):.0f} | {statistics.mean(d):.0f} | "
                f"{ratio:+.1%} | {'yes' if met else 'no'} | {statistics.mean(t5):.0f} | {statistics.mean(d5):.0f} | "
                f"{ratio5:+.1%} |")
    text = "\n".join(lines)
    if named:
        text += "\n\nRuns (tag/stem, benchmarks/results/learning/): " + "; ".join(
            f"{task} TRPO {a[0]}/{a[1]}, Dual {b[0]}/{b[1]}" for task, (a, b) in sources.items()
            if task in result["tasks"])
    tasks = list(result["tasks"])
    if tasks:
        # one IQM line per Dual variant run on every task, on the seeds it shares with TRPO on all
        variants = [(m, runs) for m, runs in dual_runs.items() if all(t in runs for t in tasks)]
        sentences = []
        for mechanism, runs_of in variants:
            seeds = sorted(set.intersection(*(set(trpo_runs[t]) & set(runs_of[t]) for t in tasks)))
            if not seeds:
                continue
            scale = {task: statistics.mean(final(trpo_runs[task][s]) for s in seeds) for task in tasks}
            agg = {algo: iqm_ci(np.array([[final(runs[task][s]) / scale[task] for task in tasks] for s in seeds]),
                                reps)
                   for algo, runs in (("trpo", trpo_runs), ("dual", runs_of))}
            entry = {"tasks": tasks, "seeds": seeds, **{k: list(v) for k, v in agg.items()},
                     "goal_met": agg["dual"][0] >= agg["trpo"][0]}
            if mechanism:
                result.setdefault("aggregate_screens", {})[mechanism] = entry
            else:
                result["aggregate"] = entry
            name = "Dual TRPO" if not mechanism else f"Dual TRPO {mechanism}"
            sentences.append(
                f"seeds {','.join(map(str, seeds))}: IQM TRPO {agg['trpo'][0]:.2f} [{agg['trpo'][1]:.2f}, "
                f"{agg['trpo'][2]:.2f}], {name} {agg['dual'][0]:.2f} [{agg['dual'][1]:.2f}, {agg['dual'][2]:.2f}]")
        text += ("\n\nAggregate over " + ", ".join(tasks) + " (final returns divided by TRPO's mean on the task "
                 "over the same seeds; 95% CIs): " + "; ".join(sentences))
    return text, result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tag", default="1M_final")
    parser.add_argument("--screen-tag", help="also list the screened mechanisms of this tag (dual_<task>_<mech>)")
    parser.add_argument("--shipped", action="store_true",
                        help="each task's rows from the runs of the shipped configs (SHIPPED), not --tag's")
    parser.add_argument("--candidate", choices=sorted(CANDIDATES),
                        help="CANDIDATE_TRPO's runs against this candidate default's Dual runs (CANDIDATES)")
    parser.add_argument("--out", type=Path, help="write the table here (and the numbers beside it as .json)")
    parser.add_argument("--reps", type=int, default=20_000, help="bootstrap resamples")
    args = parser.parse_args(argv)
    if args.shipped and args.candidate:
        parser.error("--shipped and --candidate choose the Dual runs two ways; give one")
    sources = candidate_sources(args.candidate) if args.candidate else SHIPPED if args.shipped else None
    text, result = build(args.tag, args.reps, args.screen_tag, sources)
    if not result["tasks"]:
        print(f"no finished TRPO/Dual pairs under {LEARNING}", file=sys.stderr)
        return 1
    emit(text, result, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
