"""The sparse benchmark: TRPO, TRPO-EXP (RND) and Dual TRPO on cartpole-swingup_sparse, and the goal.

    python -m benchmarks.dual_sparse --out benchmarks/results/dual_sparse.md
    python -m benchmarks.dual_sparse --task pendulum --out benchmarks/results/dual_sparse_pendulum.md

Reads, never runs. Reads the per-run JSON of ``python -m benchmarks.learning`` (3M simulator
frames, the ``configs/sparse/*_ar4`` configs, 10 final deterministic episodes): the runs of
:data:`SOURCES` (tag, run stem). Per algorithm and seed, with the success threshold 600:

* frames to first success: the first evaluation (5 episodes every 25k frames, or the final
  one, which is the curve's last point) whose mean return is >= 600; "-" if none;
* best: the highest evaluation of the run (the final one included);
* final: the final deterministic evaluation (10 episodes), and beside it the sampled one
  (``eval.final_sampled``: the stochastic policy, the one that collected the data);
* kept: for a seed that reached 600, final >= best / 2 ("a seed that reaches the reward keeps it").

``--task pendulum`` reads the stretch task instead (dm-control pendulum-swingup, threshold 400,
4 seeds of TRPO and Dual TRPO; :data:`TASKS`): the same table, and the same comparison, which is
reported there but not set as a goal.

The goal, for each (Dual TRPO, TRPO) pair of :data:`PAIRS` (the two share every learner setting:
the shipped 8192 frames per batch, and the 4096 of the seed-0 lever probes,
``benchmarks/results/learning/probe_ar4_b4096/``), on the seeds both have:

* ``ends_600``: the final return is >= 600 on >= 6 of 8 seeds (scaled: >= 3/4 of its seeds,
  and at least 8 seeds before the goal counts as met);
* ``beats_trpo``: more seeds succeed than TRPO's, or the median frames to first success (over the
  seeds that succeeded) is <= half TRPO's;
* ``keeps``: every seed that reached 600 kept it.
"""
from __future__ import annotations

import statistics

from benchmarks.common import LEARNING, final, table_main
from benchmarks.common import load_runs as load

THRESHOLD = 600.0  # cartpole-swingup_sparse's success threshold
SEEDS_GOAL = 8  # the goal is stated on 8 seeds of TRPO and Dual TRPO
SHIPPED_DUAL = "Dual TRPO (shipped: ESS guard 0.9 + π on 2 of 8 copies, 8192)"
SOURCES: dict[str, tuple[str, str]] = {
    # the shipped configs/sparse/*_cartpole_ar4.yaml (8192 frames per batch; Dual TRPO with
    # dual.ess_min 0.9 and dual.target_share 0.25). Their runs set collector.frames_per_batch=8192
    # (and the dual.* keys) with --set on files that did not yet hold them: the same settings.
    "TRPO (shipped, 8192 frames per batch)": ("sparse_ar4_3M_b8192", "trpo_cartpole_ar4"),
    "TRPO-EXP RND (shipped, 8192)": ("sparse_ar4_3M_b8192", "trpo_rnd_cartpole_ar4"),
    SHIPPED_DUAL: ("sparse_ar4_3M_share025", "dual_cartpole_ar4"),
    "Dual TRPO, ESS guard 0.9 alone (session 9's config), 8192": ("sparse_ar4_3M_ess_b8192", "dual_cartpole_ar4"),
    # 4096 frames per batch (the lever probes' batch, learning/probe_ar4_b4096/; the shipped ar4
    # configs use 8192)
    "TRPO, 4096 frames per batch": ("sparse_ar4_3M", "trpo_cartpole_ar4"),
    "Dual TRPO + ESS guard, 4096": ("sparse_ar4_3M_ess", "dual_cartpole_ar4"),
    "Dual TRPO, report variant (sync every 10), 4096": ("sparse_ar4_3M", "dual_cartpole_ar4"),
    # screens at 4096, seeds 0-1 at most: on top of the report variant (bound), of the guard (others)
    "screen 4096: report + dense bound (actor sync, KL 0.01)": ("sparse_ar4_3M_bound", "dual_cartpole_ar4"),
    "screen 4096: guard + max_kl 0.01": ("sparse_ar4_3M_ess_kl001", "dual_cartpole_ar4"),
    "screen 4096: guard + β decayed to 0 by 2M": ("sparse_ar4_3M_ess_decay2M", "dual_cartpole_ar4"),
    # on top of the guard at 8192: screened on seeds 1 and 5 (the guard alone
    # misses both); target_share ran on all 8 seeds (shipped, above), the entropy bonus on 4
    "screen 8192: guard + μ entropy bonus 0.01 (μ keeps its noise)": ("sparse_ar4_3M_ent001", "dual_cartpole_ar4"),
    "screen 8192: guard + β 0.25": ("sparse_ar4_3M_beta025", "dual_cartpole_ar4"),
    # the bonus's inputs (novelty.features), seeds 0-3: RND on the position entries alone (cart x,
    # cos and sin of the pole's angle; observation features 0-2), not the velocities
    "screen 8192: TRPO-EXP RND, bonus on the position features 0-2": ("sparse_cartpole_pos_screen_3M",
                                                                       "trpo_rnd_cartpole_ar4"),
}
PAIRS: list[tuple[str, str]] = [(SHIPPED_DUAL, "TRPO (shipped, 8192 frames per batch)"),
                                 ("Dual TRPO, ESS guard 0.9 alone (session 9's config), 8192",
                                  "TRPO (shipped, 8192 frames per batch)"),
                                 ("Dual TRPO + ESS guard, 4096", "TRPO, 4096 frames per batch")]
# the stretch task: configs/sparse/{trpo,dual}_pendulum_ar4.yaml, the cartpole learner settings
PENDULUM_DUAL = "Dual TRPO (the shipped sparse settings: ESS guard 0.9 + π on 2 of 8 copies, 8192)"
PENDULUM_SOURCES: dict[str, tuple[str, str]] = {
    "TRPO (8192 frames per batch)": ("sparse_pend_ar4_3M", "trpo_pendulum_ar4"),
    PENDULUM_DUAL: ("sparse_pend_ar4_3M", "dual_pendulum_ar4"),
}
# --task: (title, success threshold, seeds the comparison is stated on, sources, pairs, what the
# comparison line is called)
TASKS: dict[str, tuple[str, float, int, dict, list, str]] = {
    "cartpole": ("cartpole-swingup_sparse", THRESHOLD, SEEDS_GOAL, SOURCES, PAIRS, "Goal"),
    "pendulum": ("pendulum-swingup (stretch)", 400.0, 4, PENDULUM_SOURCES,
                 [(PENDULUM_DUAL, "TRPO (8192 frames per batch)")], "Comparison (a stretch task: reported, not a goal)"),
}


def curve(record: dict) -> list[tuple[int, float]]:
    return [(int(p["frames"]), float(p["eval_return"])) for p in record["eval_curve"]]


def first_success(record: dict, threshold: float = THRESHOLD) -> int | None:
    """Frames at the first evaluation whose mean return is >= ``threshold``, or None."""
    hit = next((f for f, r in curve(record) if r >= threshold), None)
    if hit is None and final(record) >= threshold:
        return int(record["summary"]["frames"])
    return hit


def best(record: dict) -> float:
    return max([r for _, r in curve(record)] + [final(record)])


def sampled(record: dict) -> float | None:
    value = record["summary"].get("final_sampled_return_mean")
    return None if value is None else float(value)


def seed_row(record: dict, threshold: float = THRESHOLD) -> dict:
    first, top, end = first_success(record, threshold), best(record), final(record)
    return {"first_success": first, "best": top, "final": end, "sampled": sampled(record),
            "ends_above": end >= threshold, "kept": None if first is None else end >= top / 2}


def summarise(found: dict[int, dict], threshold: float = THRESHOLD) -> dict:
    seeds = sorted(found)
    rows = {s: seed_row(found[s], threshold) for s in seeds}
    firsts = [rows[s]["first_success"] for s in seeds if rows[s]["first_success"] is not None]
    return {"seeds": seeds, "per_seed": {str(s): rows[s] for s in seeds},
            "n_success": len(firsts), "n_ends_above": sum(rows[s]["ends_above"] for s in seeds),
            "median_frames_to_success": statistics.median(firsts) if firsts else None,
            "n_lost": sum(rows[s]["kept"] is False for s in seeds)}


def goal(chosen: dict, reference: dict, seeds_goal: int = SEEDS_GOAL) -> dict:
    n, n_ref = len(chosen["seeds"]), len(reference["seeds"])
    ends = chosen["n_ends_above"] >= 0.75 * n if n else False
    more = chosen["n_success"] > reference["n_success"]
    ref_median, median = reference["median_frames_to_success"], chosen["median_frames_to_success"]
    faster = median is not None and ref_median is not None and median <= ref_median / 2
    complete, keeps = n >= seeds_goal and n_ref >= seeds_goal, chosen["n_lost"] == 0
    return {"seeds": n, "reference_seeds": n_ref, "complete": complete, "ends_600": ends,
            "more_successes": more, "half_frames": faster, "beats_trpo": more or faster, "keeps": keeps,
            "met": complete and ends and (more or faster) and keeps}


def _fmt(values, spec: str = ".0f") -> str:
    return ", ".join("-" if v is None else (f"{v / 1e6:.2f}M" if spec == "M" else f"{v:{spec}}") for v in values)


def build(sources: dict[str, tuple[str, str]] = SOURCES, pairs: list[tuple[str, str]] = PAIRS,
          threshold: float = THRESHOLD, title: str = "cartpole-swingup_sparse",
          seeds_goal: int = SEEDS_GOAL, label: str = "Goal") -> tuple[str, dict]:
    t = f"{threshold:g}"
    lines = [f"| algorithm ({title}, 3M frames) | seeds | success (≥ {t} once) "
             f"| final ≥ {t} | frames to first success | median | best | final (10 ep.) | sampled final "
             "| lost (final < best/2) |", "|---|---|---|---|---|---|---|---|---|---|"]
    result: dict = {"task": title, "threshold": threshold, "algorithms": {}}
    loaded = {name: load(LEARNING / tag, stem) for name, (tag, stem) in sources.items()}
    for name, (tag, stem) in sources.items():
        found = loaded[name]
        if not found:
            continue
        entry = summarise(found, threshold)
        entry["source"] = f"{tag}/{stem}"
        result["algorithms"][name] = entry
        rows = [entry["per_seed"][str(s)] for s in entry["seeds"]]
        n = len(entry["seeds"])
        median = entry["median_frames_to_success"]
        lines.append(f"| {name} | {','.join(map(str, entry['seeds']))} | {entry['n_success']}/{n} "
                     f"| {entry['n_ends_above']}/{n} | {_fmt([r['first_success'] for r in rows], 'M')} "
                     f"| {'-' if median is None else f'{median / 1e6:.2f}M'} | {_fmt([r['best'] for r in rows])} "
                     f"| {_fmt([r['final'] for r in rows])} | {_fmt([r['sampled'] for r in rows])} "
                     f"| {entry['n_lost']} |")
    text = "\n".join(lines)
    algos = result["algorithms"]
    result["goals"] = {}
    for chosen, reference in pairs:
        if chosen not in algos or reference not in algos:
            continue
        # on the seeds both have, so that counts of successes compare like with like
        common = sorted(set(algos[chosen]["seeds"]) & set(algos[reference]["seeds"]))
        g = goal(*(summarise({s: loaded[name][s] for s in common}, threshold) for name in (chosen, reference)),
                 seeds_goal=seeds_goal)
        result["goals"][f"{chosen} vs {reference}"] = g
        yes = (lambda b: "yes" if b else "no")
        text += (f"\n\n{label} ({chosen} against {reference}, on the {g['seeds']} seeds both have"
                 f"{'' if g['complete'] else f'; incomplete: the goal is stated on {seeds_goal} seeds each'}): "
                 f"final ≥ {t} on ≥ 3/4 of seeds {yes(g['ends_600'])}; more successes than {reference} "
                 f"{yes(g['more_successes'])}, or ≤ half its median frames {yes(g['half_frames'])}; "
                 f"every successful seed keeps it {yes(g['keeps'])}; met: {yes(g['met'])}.")
    return text, result


def build_task(task: str = "cartpole") -> tuple[str, dict]:
    """:func:`build` on one of :data:`TASKS`."""
    title, threshold, seeds_goal, sources, pairs, label = TASKS[task]
    return build(sources, pairs, threshold, title, seeds_goal, label)


def main(argv: list[str] | None = None) -> int:
    return table_main(__doc__, build_task, lambda result: not result["algorithms"], argv,
                      lambda parser: parser.add_argument("--task", choices=sorted(TASKS), default="cartpole",
                                                         help="which sparse task's runs (default cartpole)"))


if __name__ == "__main__":
    raise SystemExit(main())
