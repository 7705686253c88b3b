"""Every generated table and figure of README.md, BENCHMARKS.md and benchmarks/results/, from the raw JSON.

    python -m benchmarks.tables           # rewrite them all
    python -m benchmarks.tables --check   # write nothing; exit 1 listing what differs from what is committed

Reads, never runs. Three kinds of output, each from the committed run records under benchmarks/results/:

* result tables (:func:`result_files`): ``benchmarks/results/<name>.md`` and the numbers beside it as
  ``<name>.json``, from the table scripts' own ``build`` functions (dual_final, dual_beta, dual_sparse,
  trpo_goals, peers, trpo_ablation, trpo_dynamics), exactly as their ``--out`` / ``--table`` write them;
* figures (:func:`figures`): each PNG with the data it plots beside it (``<name>.json``). ``--check``
  compares that data, not pixels; a PNG is redrawn when its data changes or the PNG is missing;
* the blocks between ``<!-- BEGIN name -->`` and ``<!-- END name -->`` in README.md and BENCHMARKS.md
  (:func:`blocks`): summarize.py's tables (update_docs.TABLES) and the compact tables of this module.

Seeds: a config was chosen on seeds 0-4 (:data:`CHOSEN`); the tables of the shipped configs show those
seeds and the seeds run after the choice (which did not choose it) side by side.
"""
from __future__ import annotations

import argparse
import functools
import json
import re
import statistics
from pathlib import Path

import numpy as np

from benchmarks import dual_beta, dual_final, dual_sparse, peers, trpo_ablation, trpo_dynamics, trpo_goals, update_docs
from benchmarks.common import LEARNING, RESULTS, ROOT, final, last5
from benchmarks.common import load_runs as load
from benchmarks.summarize import table as summarize_table

DOCS = ("README.md", "BENCHMARKS.md")
CHOSEN = frozenset(range(5))  # the seeds every shipped dense config was chosen on
REPS = 10_000  # bootstrap resamples of the mean's and of a ratio's interval
CURVE_REPS = 2_000  # bootstrap resamples of a curve point's IQM interval
TASK_NAMES = {"hopper": "Hopper-v5", "walker": "Walker2d-v5", "halfcheetah": "HalfCheetah-v5", "humanoid": "Humanoid-v5"}
# TRPO-EXP's newest runs per task: Walker2d-v5 on today's generic defaults (the beta grid's beta 0.1 row);
# the others are Table 6.1's runs of 2026-12-13 (GAE lambda 0.98; Humanoid-v5 has RND runs only)
EXP: dict[str, tuple[str, str]] = {"hopper": ("1M", "trpo_nrnd_hopper"), "walker": ("1M_beta0.1", "trpo_nrnd_walker"),
                                   "halfcheetah": ("1M", "trpo_nrnd_halfcheetah"), "humanoid": ("1M", "trpo_rnd_humanoid")}
EXP_TODAY = {"walker"}  # tasks whose TRPO-EXP runs are on today's defaults
SPARSE_SHIPPED = {"TRPO": "TRPO (shipped, 8192 frames per batch)", "TRPO-EXP RND": "TRPO-EXP RND (shipped, 8192)",
                  "Dual TRPO": dual_sparse.SHIPPED_DUAL}
# Intel Xeon hosts up to 2026-12-19, AMD EPYC hosts from 2026-12-20 (the run records name no CPU)
AMD_FROM = "2026-12-20"


@functools.lru_cache(maxsize=None)
def _dual_final(tag: str = "1M_final", screen_tag: str | None = None, sources: str | None = None) -> tuple[str, dict]:
    """dual_final.build, once per run of this command (its bootstrap takes seconds): ``sources`` is
    "shipped", a candidate's name, or None (``tag``'s own runs)."""
    named = None if sources is None else dual_final.SHIPPED if sources == "shipped" else \
        dual_final.candidate_sources(sources)
    return dual_final.build(tag, screen_tag=screen_tag, sources=named)


@functools.lru_cache(maxsize=None)
def _dual_beta() -> tuple[str, dict]:
    return dual_beta.build()


@functools.lru_cache(maxsize=None)
def _trpo_goals() -> tuple[str, dict]:
    return trpo_goals.build()


def host(date: str) -> str:
    return "AMD EPYC" if date[:10] >= AMD_FROM else "Intel Xeon"


# --------------------------------------------------------------------------- statistics
def mean_ci(values: list[float], reps: int = REPS, seed: int = 0) -> tuple[float, float, float]:
    """Mean and 95% percentile-bootstrap interval of it (seeds resampled); a point for one value."""
    x = np.asarray(values, dtype=float)
    if x.size < 2:
        return float(x.mean()), float(x.mean()), float(x.mean())
    boot = np.random.default_rng(seed).choice(x, (reps, x.size)).mean(1)
    return float(x.mean()), float(np.percentile(boot, 2.5)), float(np.percentile(boot, 97.5))


def iqm_band(values: np.ndarray, reps: int = CURVE_REPS, seed: int = 0) -> tuple[np.ndarray, ...]:
    """IQM over runs (axis 0) per point and its 95% percentile-bootstrap interval (runs resampled)."""
    from scipy.stats import trim_mean

    iqm = trim_mean(values, 0.25, axis=0)
    if values.shape[0] < 2:
        return iqm, iqm.copy(), iqm.copy()
    idx = np.random.default_rng(seed).integers(0, values.shape[0], (reps, values.shape[0]))
    boot = trim_mean(values[idx], 0.25, axis=1)
    return iqm, np.percentile(boot, 2.5, axis=0), np.percentile(boot, 97.5, axis=0)


def _seeds(seeds) -> str:
    """0,1,2,3,4 -> 0-4 (runs of consecutive seeds shortened)."""
    seeds, out, i = sorted(seeds), [], 0
    while i < len(seeds):
        j = i
        while j + 1 < len(seeds) and seeds[j + 1] == seeds[j] + 1:
            j += 1
        out.append(str(seeds[i]) if i == j else f"{seeds[i]}-{seeds[j]}")
        i = j + 1
    return ",".join(out)


def _cell(values: list[float]) -> str:
    if not values:
        return "—"
    m, lo, hi = mean_ci(values)
    return f"{m:.0f} [{lo:.0f}, {hi:.0f}] ({len(values)})" if len(values) > 1 else f"{m:.0f} (1)"


def _change(a: list[float], b: list[float]) -> str:
    """mean(a) / mean(b) - 1 and its 95% interval (dual_beta.change_ci: each side's seeds resampled)."""
    if not a or not b:
        return "—"
    change = statistics.mean(a) / statistics.mean(b) - 1
    if min(len(a), len(b)) < dual_beta.CI_MIN_SEEDS:
        return f"{change:+.0%} (no interval)"
    low, high = dual_beta.change_ci(a, b)
    return f"{change:+.0%} [{low:+.0%}, {high:+.0%}]"


# --------------------------------------------------------------------------- the shipped configs
def shipped_runs() -> dict[str, dict[str, dict[int, dict]]]:
    """task -> {"TRPO", "Dual TRPO", "TRPO-EXP"} -> seed -> run record of the shipped configs' runs."""
    out = {}
    for task, ((t_tag, t_stem), (d_tag, d_stem)) in dual_final.SHIPPED.items():
        out[task] = {"TRPO": load(LEARNING / t_tag, t_stem), "Dual TRPO": load(LEARNING / d_tag, d_stem),
                     "TRPO-EXP": load(LEARNING / EXP[task][0], EXP[task][1])}
    return out


def results_dense() -> str:
    """The README's headline: per task, TRPO and Dual TRPO on the seeds that chose the configs and on the
    seeds run after, with 95% intervals; TRPO-EXP's newest runs beside them."""
    runs = shipped_runs()
    lines = ["| task | seeds that chose the config | TRPO | Dual TRPO | Dual vs TRPO | later seeds | TRPO, later "
             "| Dual TRPO, later | Dual vs TRPO, later | TRPO-EXP (newest runs) |",
             "| --- |" + " --- |" * 9]
    for task, by in runs.items():
        t, d = by["TRPO"], by["Dual TRPO"]
        shared = sorted(set(t) & set(d))
        chosen = [s for s in shared if s in CHOSEN]
        later = sorted((set(t) | set(d)) - CHOSEN)
        later_shared = [s for s in later if s in t and s in d]
        tc, dc = [final(t[s]) for s in chosen], [final(d[s]) for s in chosen]
        tl, dl = [final(t[s]) for s in later if s in t], [final(d[s]) for s in later if s in d]
        exp = by["TRPO-EXP"]
        exp_name = EXP[task][1].split("_")[1].upper()
        exp_cell = (f"{exp_name} {_cell([final(r) for r in exp.values()])}"
                    + ("" if task in EXP_TODAY else " †")) if exp else "—"
        lines.append(
            f"| {TASK_NAMES[task]} | {_seeds(chosen)} | {_cell(tc)} | {_cell(dc)} | {_change(dc, tc)} "
            f"| {_seeds(later) or 'none'} | {_cell(tl)} | {_cell(dl)} "
            f"| {_change([final(d[s]) for s in later_shared], [final(t[s]) for s in later_shared]) if later_shared else '—'} "
            f"| {exp_cell} |")
    return "\n".join(lines)


HELDOUT_DENSE_TAG = "1M_heldout"  # the shipped dense configs on seeds 10-14, which no choice looked at
HELDOUT_DENSE_SEEDS = tuple(range(10, 15))


def heldout_dense(tag: str = HELDOUT_DENSE_TAG, seeds: tuple[int, ...] = HELDOUT_DENSE_SEEDS) -> str:
    """The shipped dense configs (``trpo_<task>``, ``dual_<task>``) on held-out seeds: per task each seed's
    final return, the means with 95% intervals, Dual's change against TRPO on the seeds both have, and the
    dense rule (Dual's mean >= TRPO's - 5%), judged only once both sides have every seed."""
    lines = [f"| task (seeds {_seeds(seeds)}, no choice looked at them) | TRPO final per seed | Dual final per seed "
             "| TRPO | Dual TRPO | Dual vs TRPO | Dual ≥ TRPO − 5% | last-5: Dual vs TRPO |",
             "| --- |" + " --- |" * 7]
    any_run = False
    for task, name in TASK_NAMES.items():
        t, d = load(LEARNING / tag, f"trpo_{task}"), load(LEARNING / tag, f"dual_{task}")
        t = {s: r for s, r in t.items() if s in seeds}
        d = {s: r for s, r in d.items() if s in seeds}
        any_run = any_run or bool(t or d)
        shared = sorted(set(t) & set(d))
        tf, df = [final(t[s]) for s in shared], [final(d[s]) for s in shared]
        if len(shared) == len(seeds):
            goal = "yes" if statistics.mean(df) >= (1 - dual_final.TOLERANCE) * statistics.mean(tf) else "**no**"
        else:
            goal = f"open ({len(shared)} of {len(seeds)} seeds)"
        per = lambda runs: ", ".join(f"{final(runs[s]):.0f}" for s in sorted(runs)) or "—"
        lines.append(f"| {name} | {per(t)} | {per(d)} | {_cell([final(r) for r in t.values()])} "
                     f"| {_cell([final(r) for r in d.values()])} | {_change(df, tf)} | {goal} "
                     f"| {_change([last5(d[s]) for s in shared], [last5(t[s]) for s in shared])} |")
    if not any_run:
        return f"No runs under `benchmarks/results/learning/{tag}/` yet."
    return "\n".join(lines)


def results_dense_last5() -> str:
    """The same runs scored by the mean of their last five evaluations (the last 250k frames), every seed."""
    runs = shipped_runs()
    lines = ["| task | seeds | TRPO, last-5 | Dual TRPO, last-5 | Dual vs TRPO, last-5 |", "| --- |" + " --- |" * 4]
    for task, by in runs.items():
        t, d = by["TRPO"], by["Dual TRPO"]
        shared = sorted(set(t) & set(d))
        a, b = [last5(d[s]) for s in shared], [last5(t[s]) for s in shared]
        lines.append(f"| {TASK_NAMES[task]} | {_seeds(shared)} | {_cell(b)} | {_cell(a)} | {_change(a, b)} |")
    return "\n".join(lines)


def results_sparse() -> str:
    """Cartpole-swingup_sparse and pendulum-swingup at 3M frames: seeds that end at the threshold, per algorithm."""
    from scipy.stats import fisher_exact

    _, cart = dual_sparse.build_task("cartpole")
    _, pend = dual_sparse.build_task("pendulum")
    algos = cart["algorithms"]
    lines = ["| task (3M frames, action repeat 4) | TRPO | TRPO-EXP RND | Dual TRPO | Dual against TRPO |",
             "| --- | --- | --- | --- | --- |"]
    cells, n = {}, {}
    for short, name in SPARSE_SHIPPED.items():
        e = algos[name]
        n[short] = (e["n_ends_above"], len(e["seeds"]))
        med = e["median_frames_to_success"]
        cells[short] = (f"{e['n_ends_above']} of {len(e['seeds'])} (seeds {_seeds(e['seeds'])}); first ≥ 600 at "
                        f"{'-' if med is None else f'{med / 1e6:.2f}M'} (median)")
    (a, na), (b, nb) = n["Dual TRPO"], n["TRPO"]
    p = fisher_exact([[a, na - a], [b, nb - b]])[1]
    lines.append(f"| cartpole-swingup_sparse: seeds ending ≥ 600 | {cells['TRPO']} | {cells['TRPO-EXP RND']} "
                 f"| {cells['Dual TRPO']} | Fisher exact p = {p:.2f} |")
    pa = pend["algorithms"]
    pt, pdual = pa["TRPO (8192 frames per batch)"], pa[dual_sparse.PENDULUM_DUAL]

    def pc(e):
        return (f"{e['n_ends_above']} of {len(e['seeds'])}; first ≥ 400 at "
                f"{e['median_frames_to_success'] / 1e6:.2f}M (median)")
    lines.append(f"| pendulum-swingup: seeds ending ≥ 400 | {pc(pt)} | not run | {pc(pdual)} | same |")
    return "\n".join(lines)


def aggregate_sentence() -> str:
    _, r = _dual_final(sources="shipped")
    a = r["aggregate"]
    return (f"IQM over the four tasks of final returns divided by TRPO's mean on each task, seeds "
            f"{_seeds(a['seeds'])} (the seeds that chose the configs; 95% stratified-bootstrap CI): TRPO "
            f"{a['trpo'][0]:.2f} [{a['trpo'][1]:.2f}, {a['trpo'][2]:.2f}], Dual TRPO {a['dual'][0]:.2f} "
            f"[{a['dual'][1]:.2f}, {a['dual'][2]:.2f}].")


# --------------------------------------------------------------------------- candidates against today's baselines
CANDIDATE_LABELS = {"shipped": "Dual TRPO (shipped)", "klpen": "+ KL(μ‖π) penalty, λ 1 (`dual.behavior_kl_coef=1`)",
                    "klada": "+ adaptive λ, target 0.004 (`dual.behavior_kl_target=0.004`)",
                    "decay": "+ bonus annealed to 0 by 500k (`novelty.beta_decay_frames=500000`)"}


def candidates() -> str:
    """Every Dual default candidate and the shipped Dual, task by task, against the TRPO runs it was screened
    against and against today's shipped TRPO, with the dense rule (every task >= TRPO - 5%) on each."""
    lines = ["| Dual TRPO variant | task | seeds | Dual mean | vs the TRPO it was chosen or rejected against | "
             "vs today's shipped TRPO, same seeds | rule (≥ −5%) vs today's |", "| --- |" + " --- |" * 6]
    today = {task: load(LEARNING / a[0], a[1]) for task, (a, _) in dual_final.SHIPPED.items()}
    for name in ("shipped", *dual_final.CANDIDATES):
        if name == "klada0":
            continue
        if name == "shipped":
            # chosen against CANDIDATE_TRPO's runs, except Hopper-v5, whose pair was rerun together on its own
            # critic fit (dual_final.SHIPPED's hopper entry)
            sources = {task: (a if task == "hopper" else dual_final.CANDIDATE_TRPO[task], b)
                       for task, (a, b) in dual_final.SHIPPED.items()}
        else:
            sources = dual_final.candidate_sources(name)
        for task, ((t_tag, t_stem), (d_tag, d_stem)) in sources.items():
            screened, dual = load(LEARNING / t_tag, t_stem), load(LEARNING / d_tag, d_stem)
            seeds = sorted(set(dual) & set(screened) & set(today[task]))
            if not seeds:
                continue
            dm = statistics.mean(final(dual[s]) for s in seeds)
            vs_old = dm / statistics.mean(final(screened[s]) for s in seeds) - 1
            vs_new = dm / statistics.mean(final(today[task][s]) for s in seeds) - 1
            lines.append(f"| {CANDIDATE_LABELS[name]} | {TASK_NAMES[task]} | {_seeds(seeds)} | {dm:.0f} | {vs_old:+.1%} "
                         f"| {vs_new:+.1%} | {'met' if vs_new >= -dual_final.TOLERANCE else '**missed**'} |")
    return "\n".join(lines)


# --------------------------------------------------------------------------- bonus robustness, compact
def dual_beta_compact() -> str:
    _, r = _dual_beta()
    lines = ["| Walker2d-v5, 1M frames | β 0.1: mean (seeds) | β 1 vs β 0.1 [95% CI] | β 5 vs β 0.1 [95% CI] |",
             "| --- | --- | --- | --- |"]
    for name, e in r["algorithms"].items():
        b = e["betas"]
        if "0.1" not in b:
            continue

        def ch(key):
            if key not in b:
                return "not run"
            x = b[key]
            ci = x["change_ci95"]
            band = "" if ci is None else f" [{ci[0]:+.0%}, {ci[1]:+.0%}]"
            return f"{x['change_vs_0.1']:+.0%}{band} (seeds {_seeds(x['change_seeds'])})"
        lines.append(f"| {name} | {statistics.mean(b['0.1']['final']):.0f} ({_seeds(b['0.1']['seeds'])}) "
                     f"| {ch('1.0')} | {ch('5.0')} |")
    ref = r.get("reference")
    if ref:
        lines.append(f"| TRPO (no bonus) | {statistics.mean(ref['final']):.0f} ({_seeds(ref['seeds'])}) | — | — |")
    return "\n".join(lines)


# --------------------------------------------------------------------------- throughput
def _record_host(rec: dict) -> str:
    """The CPU a record names (``machine.cpu_model``), else the host of its date."""
    model = (rec.get("machine") or {}).get("cpu_model")
    return model if model else host(rec["date"])


def throughput() -> str:
    lines = ["| record | date | host | commit | config | task | collection frames/s (/ raw) | TRPO frames/s "
             "| Dual TRPO frames/s | sb3-contrib TRPO | ours / sb3-contrib | raw simulator steps/s |",
             "| --- |" + " --- |" * 11]
    records = []
    for path in sorted(RESULTS.glob("throughput_*.json")):
        rec = json.loads(path.read_text())
        if "median_fps" in rec and "date" in rec:
            records.append((rec["date"], path.name, rec))
    for date, name, rec in sorted(records, reverse=True):
        fps = rec["median_fps"]
        ratio = (rec.get("ratio_to_sb3_trpo") or {}).get("train_trpo")
        settings = rec.get("settings") or {}
        cfg = settings.get("config", "configs/base.yaml")

        def f(key):
            return "—" if fps.get(key) is None else f"{fps[key]:,.0f}"
        collect = "—" if fps.get("collect") is None else f"{fps['collect']:,.0f} ({fps['collect'] / fps['raw_gym']:.2f})"
        lines.append(f"| `{name}` | {date[:16]} | {_record_host(rec)} | {rec.get('git_commit', '—')} | `{cfg}` "
                     f"| {settings.get('env', 'Hopper-v5')} | {collect} | {f('train_trpo')} | {f('train_dual_trpo')} "
                     f"| {f('sb3_trpo')} | {'—' if ratio is None else f'{ratio:.2f}×'} | {f('raw_gym')} |")
    return "\n".join(lines)


def newest_throughput() -> str:
    date, name, rec = max((json.loads(p.read_text())["date"], p.name, json.loads(p.read_text()))
                          for p in RESULTS.glob("throughput_*.json") if "date" in json.loads(p.read_text())
                          and (json.loads(p.read_text()).get("settings") or {}).get("env", "Hopper-v5") == "Hopper-v5")
    fps, ratio = rec["median_fps"], (rec.get("ratio_to_sb3_trpo") or {}).get("train_trpo")
    cfg = (rec.get("settings") or {}).get("config", "configs/base.yaml")
    text = (f"Newest throughput record, `benchmarks/results/{name}` ({date[:10]}, {_record_host(rec)}, commit "
            f"{rec.get('git_commit')}, `{cfg}` on Hopper-v5, 8 env copies): ")
    if fps.get("collect") is not None:
        text += f"collection alone {fps['collect']:,.0f} frames/s ({fps['collect'] / fps['raw_gym']:.2f} of the raw simulator), "
    text += f"end-to-end TRPO {fps['train_trpo']:,.0f} frames/s, Dual TRPO {fps['train_dual_trpo']:,.0f}"
    if fps.get("sb3_trpo"):
        text += f", sb3-contrib's TRPO {fps['sb3_trpo']:,.0f} side by side ({ratio:.2f}×)"
    return text + "."


def profile_collection(task: str = "Hopper-v5", kind: str = "") -> str:
    """The newest record of benchmarks.profile_collection on ``task`` (``kind`` ``"_vectorization"``: of
    the in-process / worker-process comparison): its table, command, host and date."""
    from benchmarks import profile_collection as profile

    paths = sorted(RESULTS.glob(f"profile_collection_{task}{kind}_2*.json"),
                   key=lambda p: json.loads(p.read_text())["date"])
    if not paths:
        return "No record of `python -m benchmarks.profile_collection` yet."
    rec = json.loads(paths[-1].read_text())
    st = rec["settings"]
    head = (f"`{rec['command']}` (`benchmarks/results/{paths[-1].name}`; {rec['date'][:10]}, "
            f"{_record_host(rec)}, commit {rec['git_commit']}; `{st['config']}`, {st['env']}, {st['num_envs']} copies, "
            f"{st['frames_per_batch']} frames per batch; wall clock the median of {st['reps']} interleaved rounds of "
            f"{st['batches']} batches; raw simulator {rec['raw_simulator_fps']:,.0f} steps/s, "
            f"{rec['raw_ms_per_vector_step']:.2f} ms per step of the {st['num_envs']} copies). Per component: ms per "
            "vector step (wall-clock time scaled by the profile's share, share in brackets).")
    return head + "\n\n" + profile.table(rec)


def update_threads(task: str = "Hopper-v5") -> str:
    """The newest record of benchmarks.update_threads on ``task``: its table, command, host and date."""
    paths = sorted(RESULTS.glob(f"update_threads_{task}_2*.json"), key=lambda p: json.loads(p.read_text())["date"])
    if not paths:
        return "No record of `python -m benchmarks.update_threads` yet."
    rec = json.loads(paths[-1].read_text())
    st = rec["settings"]
    return (f"`{rec['command']}` (`benchmarks/results/{paths[-1].name}`; {rec['date'][:10]}, {_record_host(rec)}, "
            f"commit {rec['git_commit']}; `{st['config']}`, {st['env']}, {st['frames_per_batch']} frames per batch; "
            f"median over {st['reps']} interleaved rounds of {st['batches']} batches)\n\n{rec['table']}")


def _sparse_task(rec: dict) -> str:
    """The sparse cheetah a run trained on: its threshold on x and its episode length (from the config
    as resolved, else its overrides)."""
    env = (rec.get("resolved_config") or {}).get("env") or {}
    sets = dict(o.split("=", 1) for o in rec.get("overrides", []) if "=" in o)
    threshold = env.get("sparse_threshold") or sets.get("env.sparse_threshold") or 5
    steps = env.get("max_episode_steps") or sets.get("env.max_episode_steps") or 1000
    features = ((rec.get("resolved_config") or {}).get("novelty") or {}).get("features")
    seen = "" if features is None else f"; novelty on feature {features[0]} alone" if len(features) == 1 else (
        f"; novelty on features {features[0]}-{features[-1]}") if (
        features == list(range(features[0], features[-1] + 1))) else f"; novelty on features {features}"
    return f"x > {float(threshold):g}, {int(steps)} steps{seen}"


# overrides a screen's table shows in its task column or not at all (the final evaluation's length)
SCREEN_SHOWN = ("env.sparse_threshold", "env.max_episode_steps", "novelty.features", "eval.final_episodes")


def sparse_screen(tags: tuple[str, ...] = ("sparse_cheetah_screen_500k",)) -> str:
    """Per run of sparse-task screening tags (``benchmarks.learning`` records): the task's threshold and
    episode length, the frames to the first evaluation above 0 (the policy reached the rewarded region at
    all), the best and the final deterministic evaluation."""
    paths = [path for tag in tags for path in sorted((RESULTS / "learning" / tag).glob("*.json"))]
    if not paths:
        return f"No runs under `benchmarks/results/learning/{tags[0]}/` yet."
    lines = ["| task | config | settings | seed | frames | first evaluation > 0 at | evaluations > 0 "
             "| best evaluation | final (10 episodes) | host, commit |", "| --- |" + " --- |" * 9]
    for path in paths:
        rec = json.loads(path.read_text())
        curve, summary = rec["eval_curve"], rec["summary"]
        first = next((p["frames"] for p in curve if p["eval_return"] > 0), None)
        paid = sum(p["eval_return"] > 0 for p in curve)
        best = max(p["eval_return"] for p in curve)
        host_ = (rec.get("machine") or {}).get("cpu_model") or host(rec["date"])
        levers = [o for o in rec.get("overrides", []) if o.split("=", 1)[0] not in SCREEN_SHOWN]
        lines.append(f"| {_sparse_task(rec)} | `{rec['config']}` | {', '.join(f'`{o}`' for o in levers) or 'as shipped'} "
                     f"| {summary['seed']} | {summary['frames']:,} "
                     f"| {'never' if first is None else f'{first:,}'} | {paid} of {len(curve)} | {best:.0f} "
                     f"| {summary['final_eval_return_mean']:.0f} | {host_}, {rec.get('git_commit', '—')} |")
    return "\n".join(lines)


#: the layouts of the segment-length comparison: tag suffix -> (env copies, steps per copy, the overrides)
LAYOUTS = {"8x128": (8, 128, "the default"), "4x256": (4, 256, "`env.num_envs=4`"),
           "8x256": (8, 256, "`collector.frames_per_batch=2048`"), "2x512": (2, 512, "`env.num_envs=2`")}
FPS_TASKS = ("Ant-v5", "HalfCheetah-v5", "Hopper-v5")
LAYOUT_TASKS = ("Ant-v5", "HalfCheetah-v5", "Hopper-v5", "Walker2d-v5", "Humanoid-v5", "Reacher-v5", "Pusher-v5",
                "InvertedPendulum-v5", "Swimmer-v5", "InvertedDoublePendulum-v5")


def layout_ratio(layout: float, default: float) -> float | None:
    """layout/default for positive medians, default/layout for negative ones (Reacher, Pusher), so that
    > 1 means the layout did better; 0 when the layout's median is <= 0 against a positive default's (it
    lost everything the default learned); None when the layout's is the positive one (shown, not averaged)."""
    if layout > 0 and default > 0:
        return layout / default
    if layout < 0 and default < 0:
        return default / layout
    if default > 0:
        return 0.0
    return None


def segment_layouts(prefix: str = "100k_layout_", seeds: tuple[int, ...] = (0, 1, 2)) -> str:
    """Median final return over ``seeds`` of our TRPO (benchmarks.peers runs, configs/base.yaml) per task and
    env-copies x steps-per-copy layout, each layout's ratio to the default's, and the mean ratio over tasks."""
    medians: dict[str, dict[str, float]] = {}
    for name in LAYOUTS:
        folder = RESULTS / "peers" / f"{prefix}{name}"
        for task in LAYOUT_TASKS:
            values = [json.loads(path.read_text())["eval_return_mean"] for seed in seeds
                      if (path := folder / f"ours_{task}_s{seed}.json").exists()]
            if len(values) == len(seeds):
                medians.setdefault(name, {})[task] = statistics.median(values)
    if "8x128" not in medians:
        return f"No runs under `benchmarks/results/peers/{prefix}8x128/` yet."
    default = medians["8x128"]
    names = [n for n in LAYOUTS if n in medians]
    sb3 = {}  # sb3-contrib's defaults (one env x 2048 steps), from this comparison's tag or else the 100k one
    for task in LAYOUT_TASKS:
        for folder in (RESULTS / "peers" / f"{prefix}8x128", RESULTS / "peers" / "100k"):
            values = [json.loads(path.read_text())["eval_return_mean"] for seed in seeds
                      if (path := folder / f"sb3_{task}_s{seed}.json").exists()]
            if len(values) == len(seeds):
                sb3[task] = statistics.median(values)
                break
    lines = ["| task | " + " | ".join(f"{LAYOUTS[n][0]} x {LAYOUTS[n][1]}" + (" (default)" if n == "8x128" else "")
                                     for n in names) + " | sb3-contrib, 1 x 2048 |",
             "| --- |" + " --- |" * (len(names) + 1)]
    ratios: dict[str, list[float]] = {n: [] for n in names}
    for task in LAYOUT_TASKS:
        cells = []
        for n in names:
            value = medians[n].get(task)
            if value is None:
                cells.append("—")
                continue
            r = layout_ratio(value, default[task]) if task in default else None
            if n != "8x128" and r is not None:
                ratios[n].append(r)
            cells.append(f"{value:.1f}" if n == "8x128" else f"{value:.1f} ({'—' if r is None else f'{r:.2f}'})")
        lines.append(f"| {task} | " + " | ".join(cells) + (f" | {sb3[task]:.1f} |" if task in sb3 else " | — |"))
    mean_cells = ["1.00"] + [f"{statistics.mean(ratios[n]):.3f} over {len(ratios[n])} tasks" if ratios[n] else "—"
                             for n in names[1:]]
    lines.append("| mean ratio to the default | " + " | ".join(mean_cells) + " | |")
    fps = {}
    for n in names:  # the default's frames/s from its re-run beside the others (same host and day)
        folder = RESULTS / "peers" / (f"{prefix}{n}_rerun" if n == "8x128" else f"{prefix}{n}")
        values = [json.loads(path.read_text())["fps"] for task in FPS_TASKS for seed in seeds
                  if (path := folder / f"ours_{task}_s{seed}.json").exists()]
        if len(values) == len(FPS_TASKS) * len(seeds):
            fps[n] = statistics.median(values)
    if "8x128" in fps:
        cells = [f"{fps[n]:,.0f}" + ("" if n == "8x128" else f" ({fps[n] / fps['8x128']:.2f})") if n in fps else "—"
                 for n in names]
        lines.append(f"| training frames/s (median, {', '.join(FPS_TASKS)}) | " + " | ".join(cells) + " | |")
    return "\n".join(lines)


def heldout_sparse(tag: str, rows: list[tuple[str, str]], threshold: float, reference: str | tuple[str, ...],
                   seeds: tuple[int, ...] = tuple(range(10, 18)), peer: tuple[str, str] | None = None) -> str:
    """A sparse task on held-out seeds (``benchmarks.learning`` runs of ``tag``): per (label, run stem) of
    ``rows``, each seed's final and best evaluation, the seeds ending at or above ``threshold``, the
    seeds whose final fell below half their best, and the one-sided Fisher exact p of ending above the
    threshold on more seeds than the row labelled ``reference`` (one column per label when a tuple). ``peer`` (task, label): sb3-contrib's
    runs of ``task`` under ``benchmarks/results/peers/<tag>/`` as one more row (final only: sb3 is
    evaluated once, at the end)."""
    from scipy.stats import fisher_exact

    from benchmarks.dual_sparse import best, first_success

    found = {label: {s: (final(r), best(r), first_success(r, threshold)) for s, r in load(LEARNING / tag, stem).items()
                     if s in seeds} for label, stem in rows}
    if peer is not None:
        task, label = peer
        found[label] = {r["seed"]: (float(r["eval_return_mean"]), None, None) for r in peers.load_results(RESULTS / "peers" / tag)
                        if r["side"] == "sb3" and r["task"] == task and r["seed"] in seeds}
    if not any(found.values()):
        return f"No runs under `benchmarks/results/learning/{tag}/` yet."
    references = (reference,) if isinstance(reference, str) else tuple(reference)
    lines = [f"| config (seeds {seeds[0]}-{seeds[-1]}, no choice looked at them) | seeds run | final per seed "
             f"| best per seed | first ≥ {threshold:g} at (frames) | final ≥ {threshold:g} | final < best / 2 | "
             + " | ".join(f"against {r}: one-sided Fisher p" for r in references) + " |",
             "| --- |" + " --- |" * (6 + len(references))]
    for label, runs in found.items():
        got = sorted(runs)
        name = f"`{label}`" if "/" in label else label
        if not got:
            lines.append(f"| {name} | 0 | not run | — | — | — | — | " + " | ".join("—" for _ in references) + " |")
            continue
        bests = [runs[s][1] for s in got]
        wins = sum(runs[s][0] >= threshold for s in got)
        lost = "—" if None in bests else sum(runs[s][0] < runs[s][1] / 2 for s in got)
        ps = []
        for ref_label in references:
            ref = found.get(ref_label)
            shared = [s for s in got if s in (ref or {})]
            if label == ref_label or not shared:
                ps.append("—")
                continue
            a, b, n = sum(runs[s][0] >= threshold for s in shared), sum(ref[s][0] >= threshold for s in shared), len(shared)
            ps.append(f"{fisher_exact([[a, n - a], [b, n - b]], alternative='greater')[1]:.3f} ({a}/{n} against {b}/{n})")
        best_cell = "—" if None in bests else ", ".join(f"{b:.0f}" for b in bests)
        firsts = "—" if None in bests else ", ".join("never" if runs[s][2] is None else f"{runs[s][2] / 1e6:.2f}M"
                                                     for s in got)
        lines.append(f"| {name} | {len(got)} | {', '.join(f'{runs[s][0]:.0f}' for s in got)} "
                     f"| {best_cell} | {firsts} | {wins} of {len(got)} | {lost} | " + " | ".join(ps) + " |")
    return "\n".join(lines)


def sparse_distance(tag: str) -> str:
    """benchmarks.sparse_distance's record of ``tag``: its table, command, host and date."""
    path = RESULTS / f"sparse_distance_{tag}.json"
    if not path.exists():
        return f"No record of `python -m benchmarks.sparse_distance --tag {tag}` yet."
    rec = json.loads(path.read_text())
    return (f"`{rec['command']}` (`benchmarks/results/{path.name}`; {rec['date'][:10]}, {_record_host(rec)}, "
            f"commit {rec['git_commit']}; {rec['episodes']} deterministic episodes per run)\n\n{rec['table']}")


def sparse_reach(task: str = "SparseHalfCheetah-v5") -> str:
    """The newest record of benchmarks.sparse_reach on ``task``: its table, command, host and date."""
    paths = sorted(RESULTS.glob(f"sparse_reach_{task}_2*.json"), key=lambda p: json.loads(p.read_text())["date"])
    if not paths:
        return f"No record of `python -m benchmarks.sparse_reach --tasks {task}` yet."
    rec = json.loads(paths[-1].read_text())
    st = rec["settings"]
    return (f"`{rec['command']}` (`benchmarks/results/{paths[-1].name}`; {rec['date'][:10]}, {_record_host(rec)}, "
            f"commit {rec['git_commit']}; {st['episodes']} episodes per action rule, each read at every horizon; "
            f"{rec['dt']:g} s per step)\n\n{rec['table']}")


# --------------------------------------------------------------------------- learning curves
def _curve_data(found: dict[int, dict], seed: int = 0) -> dict:
    seeds = sorted(found)
    curves = [([p["frames"] for p in found[s]["eval_curve"]], [p["eval_return"] for p in found[s]["eval_curve"]])
              for s in seeds]
    end = min(f[-1] for f, _ in curves)
    grid = np.array([x for x in curves[0][0] if x <= end], dtype=float)
    values = np.stack([np.interp(grid, f, v) for f, v in curves])
    iqm, lo, hi = iqm_band(values, seed=seed)
    rnd = (lambda a: [round(float(x), 1) for x in a])
    return {"seeds": seeds, "frames": [int(x) for x in grid], "iqm": rnd(iqm), "lo": rnd(lo), "hi": rnd(hi)}


def curves_dense() -> dict:
    runs = shipped_runs()
    out = {}
    for task, by in runs.items():
        panel = {}
        for algo in ("TRPO", "TRPO-EXP", "Dual TRPO"):
            if by[algo]:
                src = {"TRPO": dual_final.SHIPPED[task][0], "Dual TRPO": dual_final.SHIPPED[task][1],
                       "TRPO-EXP": EXP[task]}[algo]
                label = algo if algo != "TRPO-EXP" else (f"TRPO-EXP {src[1].split('_')[1].upper()}"
                                                         + ("" if task in EXP_TODAY else " (2026-12-13 defaults)"))
                panel[label] = {"source": f"{src[0]}/{src[1]}", **_curve_data(by[algo])}
        out[TASK_NAMES[task]] = panel
    return out


def curves_sparse() -> dict:
    panel = {}
    for short, name in SPARSE_SHIPPED.items():
        tag, stem = dual_sparse.SOURCES[name]
        panel[short] = {"source": f"{tag}/{stem}", **_curve_data(load(LEARNING / tag, stem))}
    return {"cartpole-swingup_sparse": panel}


COLORS = {"TRPO": "black", "Dual TRPO": "C3"}


def plot_curves(data: dict, path: Path, threshold: float | None = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter

    from curiosity_rl.experiments.report import _fmt_frames

    n = len(data)
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 4 * rows), squeeze=False, layout="constrained")
    for ax, (task, panel) in zip(axes.flat, data.items()):
        for label, c in panel.items():
            color = COLORS.get(label, "C0")
            ax.plot(c["frames"], c["iqm"], color=color, label=f"{label} (n={len(c['seeds'])})", linewidth=1.8)
            if len(c["seeds"]) > 1:
                ax.fill_between(c["frames"], c["lo"], c["hi"], color=color, alpha=0.18, linewidth=0)
        if threshold is not None:
            ax.axhline(threshold, color="grey", linestyle="--", linewidth=1.2, label=f"success ({threshold:g})")
        ax.set_title(task)
        ax.set_xlabel("environment frames")
        ax.set_ylabel("evaluation return: IQM over seeds, 95% CI")
        ax.xaxis.set_major_formatter(FuncFormatter(_fmt_frames))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.savefig(path, dpi=90, metadata={"Software": None})
    plt.close(fig)


def figures() -> list[tuple[Path, dict, object]]:
    """(PNG, the data it plots, how to draw it) for every figure."""
    _, beta = _dual_beta()
    return [
        (RESULTS / "curves_dense.png", curves_dense(), lambda d, p: plot_curves(d, p)),
        (RESULTS / "curves_sparse.png", curves_sparse(), lambda d, p: plot_curves(d, p, dual_sparse.THRESHOLD)),
        # dual_beta.png's data is dual_beta.json (a result file below): drawn from it
        (RESULTS / "dual_beta.png", beta, dual_beta.plot),
    ]


# --------------------------------------------------------------------------- result files
def _pair(name: str, built: tuple[str, dict]) -> dict[Path, str]:
    text, result = built
    return {RESULTS / f"{name}.md": text + "\n", RESULTS / f"{name}.json": json.dumps(result, indent=1) + "\n"}


def result_files() -> dict[Path, str]:
    """Every generated file under benchmarks/results/ -> its content now."""
    out: dict[Path, str] = {}
    out.update(_pair("dual_final_shipped", _dual_final(sources="shipped")))
    out.update(_pair("dual_final", _dual_final(screen_tag="1M_final_screen")))
    out.update(_pair("dual_final_hcstd", _dual_final("1M_final_hcstd")))
    for name in ("klpen", "klada", "decay"):
        out.update(_pair(f"dual_final_{name}", _dual_final(sources=name)))
    out.update(_pair("dual_beta", _dual_beta()))
    out.update(_pair("dual_sparse", dual_sparse.build_task("cartpole")))
    out.update(_pair("dual_sparse_pendulum", dual_sparse.build_task("pendulum")))
    out.update(_pair("trpo_goals", _trpo_goals()))
    for tag in ("100k", "1M"):
        out[RESULTS / "peers" / tag / "table.md"] = peers.table(peers.load_results(RESULTS / "peers" / tag))
        out[RESULTS / "trpo_ablation" / tag / "table.md"] = trpo_ablation.table(RESULTS / "trpo_ablation" / tag, tag) + "\n"
    dyn = RESULTS / "trpo_dynamics"
    out[dyn / "table.md"] = "\n".join(trpo_dynamics.table(json.loads(p.read_text())) for p in sorted(dyn.glob("*.json")))
    return out


# --------------------------------------------------------------------------- document blocks
_SESSION_LABEL = re.compile(r" \(session \d+'s config\)")


def _sparse_doc_table(task: str) -> str:
    """dual_sparse's table with its labels' history notes dropped (the documents name dates, not sessions)."""
    title, threshold, seeds_goal, sources, pairs, label = dual_sparse.TASKS[task]
    relabel = (lambda s: _SESSION_LABEL.sub("", s))
    return dual_sparse.build({relabel(k): v for k, v in sources.items()},
                             [(relabel(a), relabel(b)) for a, b in pairs], threshold, title, seeds_goal, label)[0]


def blocks() -> dict[str, str]:
    """Marker name -> the text between ``<!-- BEGIN name -->`` and ``<!-- END name -->``."""
    out = {name: summarize_table(**options) for name, options in update_docs.TABLES.items()}
    out.update({
        "results_dense": results_dense(),
        "results_dense_last5": results_dense_last5(),
        "heldout_dense": heldout_dense(),
        "results_aggregate": aggregate_sentence(),
        "results_sparse": results_sparse(),
        "dual_final_shipped": _dual_final(sources="shipped")[0],
        "candidates": candidates(),
        "dual_beta_compact": dual_beta_compact(),
        "dual_sparse": _sparse_doc_table("cartpole"),
        "dual_sparse_pendulum": _sparse_doc_table("pendulum"),
        "trpo_goals_1m": _trpo_goals()[0].split("### 1M frames")[1].split("### Speed")[0].split("\n", 1)[1].strip(),
        "trpo_goals_100k": _trpo_goals()[0].split("### 1M frames")[0].split("\n", 1)[1].strip(),
        "throughput": throughput(),
        "throughput_newest": newest_throughput(),
        "profile_collection": profile_collection(),
        "profile_collection_walker": profile_collection("walker-walk"),
        "profile_vectorization": profile_collection(kind="_vectorization"),
        "update_threads": update_threads(),
        "sparse_cheetah_screen": sparse_screen(),
        "sparse_cheetah_hard_screen": sparse_screen(("sparse_cheetah100_screen_1M", "sparse_cheetah100_x10_screen_1M",
                                                     "sparse_cheetah_x20_screen_1M",
                                                     "sparse_cheetah_x20_nox_screen_1M",
                                                     "sparse_cheetah_x20_xonly_screen_1M")),
        "sparse_reach_cheetah": sparse_reach(),
        "segment_layouts": segment_layouts(),
        "sparse_distance_x20": sparse_distance("sparse_cheetah_x20_screen_1M"),
        "sparse_distance_x20_nox": sparse_distance("sparse_cheetah_x20_nox_screen_1M"),
        "sparse_distance_x20_xonly": sparse_distance("sparse_cheetah_x20_xonly_screen_1M"),
        "sparse_distance_heldout_cheetah": sparse_distance("sparse_cheetah_heldout_1M"),
        "sparse_heldout_cartpole": heldout_sparse(
            "sparse_cartpole_heldout_3M", [("sparse/dual_cartpole_ar4", "dual_cartpole_ar4"),
                                           ("sparse/trpo_cartpole_ar4", "trpo_cartpole_ar4")],
            threshold=600, reference=("sparse/trpo_cartpole_ar4", "sb3-contrib TRPO"),
            peer=("cartpole-swingup_sparse", "sb3-contrib TRPO")),
        "sparse_heldout_cheetah": heldout_sparse(
            "sparse_cheetah_heldout_1M", [("sparse/trpo_rnd_xpos_cheetah", "trpo_rnd_xpos_cheetah"),
                                          ("sparse/trpo_cheetah", "trpo_cheetah")],
            threshold=500, reference=("sparse/trpo_cheetah", "sb3-contrib TRPO"),
            peer=("SparseHalfCheetah-v5", "sb3-contrib TRPO")),
        "sparse_heldout_acrobot": heldout_sparse(
            "sparse_acrobot_heldout_3M", [("sparse/trpo_rnd_acrobot_ar4", "trpo_rnd_acrobot_ar4"),
                                          ("sparse/dual_acrobot_ar4", "dual_acrobot_ar4"),
                                          ("sparse/trpo_acrobot_ar4", "trpo_acrobot_ar4")],
            threshold=400, reference="sparse/trpo_acrobot_ar4"),
    })
    return out


def updated(text: str, found: dict[str, str]) -> str:
    for name, body in found.items():
        pattern = re.compile(rf"(<!-- BEGIN {re.escape(name)} -->).*?(<!-- END {re.escape(name)} -->)", re.S)
        text = pattern.sub(lambda m: m.group(1) + "\n" + body + "\n" + m.group(2), text)
    return text


# --------------------------------------------------------------------------- the command
def run(check: bool = False) -> list[str]:
    """Regenerate everything (or, with ``check``, only compare); the paths that differ(ed), relative to ROOT."""
    differs: list[str] = []

    def put(path: Path, content: str) -> None:
        if not path.exists() or path.read_text() != content:
            differs.append(str(path.relative_to(ROOT)))
            if not check:
                path.write_text(content)

    figs = []  # (png, data, draw, data stale?): judged before the result files (dual_beta.json) are written
    for png, data, draw in figures():
        data_path, content = png.with_suffix(".json"), json.dumps(data, indent=1) + "\n"
        figs.append((png, data, draw, content, not data_path.exists() or data_path.read_text() != content))
    for path, content in result_files().items():
        put(path, content)
    for png, data, draw, content, stale in figs:
        if png.name != "dual_beta.png":  # its data is dual_beta.json, a result file compared above
            put(png.with_suffix(".json"), content)
        if not png.exists():
            differs.append(str(png.relative_to(ROOT)))
        if not check and (stale or not png.exists()):
            draw(data, png)
    found = blocks()
    for doc in DOCS:
        put(ROOT / doc, updated((ROOT / doc).read_text(), found))
    return differs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 listing what differs")
    args = parser.parse_args(argv)
    differs = run(check=args.check)
    for path in dict.fromkeys(differs):
        print(("differs: " if args.check else "wrote: ") + path)
    if args.check:
        print("up to date" if not differs else f"{len(set(differs))} file(s) differ from what the raw JSON gives now")
        return 1 if differs else 0
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
