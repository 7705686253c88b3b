"""Result tables and learning curves from a directory of run directories.

(One module of ~600 lines: loading, grouping, statistics, plots and the markdown/CSV writer
all serve the one ``build_report`` and share its ``Run``/``Group`` records; split it by those
layers if a second consumer of any of them appears.)

    python scripts/report.py runs/sweep1            # -> runs/sweep1/report.md, report.csv, *.png

Every run directory under the root (any folder holding a ``config.yaml``) is read:
``summary.json`` for the final deterministic evaluation on extrinsic reward,
``metrics.csv`` for the learning curve (rows with an ``eval_return``), ``config.yaml`` for
the task and the algorithm variant. Runs are grouped by task (``env.name``) and algorithm
variant: ``TRPO``, ``TRPO-EXP AE`` / ``RND`` / ``NRND`` (by ``novelty.model`` and
``novelty.normalization``), ``Dual TRPO (RND)``, ``PPO``, plus ``key=value`` for any other
config key that differs between runs of the same variant (e.g. a grid over ``trpo.max_kl``).

Statistics, per task x algorithm, over seeds (one number per seed: the final evaluation's
mean return):

* mean and sample standard deviation (ddof=1);
* interquartile mean (IQM) with a 95% stratified-bootstrap percentile confidence interval,
  from ``rliable`` (Agarwal et al., 2021), ``reps`` bootstrap replications, fixed seed;
* "% improvement of Dual over baseline" as in the report's Table 6.1:
  ``100 * (mean(Dual) - mean(TRPO)) / |mean(TRPO)|``;
* an aggregate over tasks: IQM of per-task min-max normalised scores (0 = the lowest, 1 = the
  highest evaluation return seen on that task in any run at any point), stratified over tasks.

Success thresholds (``success={task: threshold}``, ``--success TASK=THRESHOLD`` on the command
line, for sparse-reward tasks): per task x algorithm, the fraction of seeds whose evaluation
return ever reached the threshold (any evaluation during training or the final one) and each
successful seed's frames to its first success; the threshold is drawn dashed on that task's
curve plot.

Learning curves: the mean over seeds of the evaluation return against environment frames,
with a 95% stratified-bootstrap CI band of that mean; the TRPO baseline is dotted (the
report's Figure 6.3). Left out, and listed in ``report.md``: runs without ``summary.json``
(unfinished or crashed), folders with a ``train.log`` but no run (trials that never started),
unreadable files; a group's curve stops at its shortest run's last evaluation, and the
aggregate uses the same number of seeds on every task (the lowest seeds).
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from curiosity_rl.training.config import flatten_keys

__all__ = ["Run", "Group", "load_runs", "group_runs", "variant_label", "first_success", "first_train_success", "parse_success",
           "build_report", "main"]

_ORDER = ["TRPO", "TRPO-EXP AE", "TRPO-EXP RND", "TRPO-EXP NRND", "Dual TRPO (RND)", "Dual TRPO (AE)", "PPO"]
_BASELINE = "TRPO"
# keys that never split a group: they name the run, the task or the variant, or do not change learning
_IGNORED = ("seed", "output_dir", "algorithm", "env.name", "env.backend", "collector.total_frames",
            "torch_threads", "device", "env.num_envs", "env.vectorization")
_IGNORED_PREFIXES = ("logger.", "eval.", "checkpoint.")
_COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"]


@dataclass
class Run:
    path: Path
    config: dict
    summary: dict
    curve: tuple[np.ndarray, np.ndarray]  # (frames, eval_return) at the evaluations
    # (frames, train_return): mean return of the training episodes that ended in each
    # iteration -- the collecting policy, i.e. the exploration policy of Dual TRPO
    train_curve: tuple[np.ndarray, np.ndarray] = (np.array([]), np.array([]))

    @property
    def task(self) -> str:
        return self.config["env"]["name"]

    @property
    def seed(self) -> int:
        return int(self.summary.get("seed", self.config.get("seed", 0)))

    @property
    def final(self) -> float:
        return float(self.summary["final_eval_return_mean"])


@dataclass
class Group:
    task: str
    algorithm: str
    runs: list[Run] = field(default_factory=list)

    @property
    def scores(self) -> np.ndarray:
        return np.array([r.final for r in self.runs], dtype=float)


# --------------------------------------------------------------------------- reading
def variant_label(config: dict) -> str:
    """``TRPO``, ``TRPO-EXP RND``, ``TRPO-EXP NRND`` (RND + reward-std normalisation), ``Dual TRPO (RND)``...

    Examples:
        >>> variant_label({"algorithm": "trpo_exp", "novelty": {"model": "rnd", "normalization": "reward_std"}})
        'TRPO-EXP NRND'
        >>> variant_label({"algorithm": "dual_trpo", "novelty": {"model": "rnd", "normalization": "none"}})
        'Dual TRPO (RND)'
    """
    algo = config.get("algorithm", "trpo")
    nov = config.get("novelty", {}) or {}
    model, norm = str(nov.get("model", "rnd")).upper(), nov.get("normalization", "none")
    if algo == "trpo":
        return "TRPO"
    if algo == "ppo":
        return "PPO"
    if algo == "trpo_exp":
        if model == "RND" and norm == "reward_std":
            return "TRPO-EXP NRND"
        return f"TRPO-EXP {model}" + ("" if norm == "none" else f" ({norm})")
    if algo == "dual_trpo":
        return f"Dual TRPO ({model}" + ("" if norm == "none" else f", {norm}") + ")"
    return algo


def _relevant(config: dict) -> dict:
    flat = flatten_keys(config)
    algo = config.get("algorithm")
    drop = ["novelty.model", "novelty.normalization"]
    out = {}
    for k, v in flat.items():
        if k in _IGNORED or k in drop or k.startswith(_IGNORED_PREFIXES):
            continue
        if k.startswith("novelty.") and algo not in ("trpo_exp", "dual_trpo"):
            continue
        if k.startswith("dual.") and algo != "dual_trpo":
            continue
        if k.startswith("ppo.") and algo != "ppo":
            continue
        if k.startswith("trpo.") and algo == "ppo":
            continue
        out[k] = v
    return out


def _read_curves(path: Path, columns: tuple[str, ...]) -> list[tuple[np.ndarray, np.ndarray]]:
    """One pass over metrics.csv: per column, (frames, values) of the rows where it is set."""
    points = {c: ([], []) for c in columns}
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            for c in columns:
                value = row.get(c, "")
                if value not in ("", None):
                    points[c][0].append(float(row["frames"]))
                    points[c][1].append(float(value))
    return [(np.array(f), np.array(v)) for f, v in points.values()]


def _with_defaults(config: dict) -> dict:
    """A run's saved config with the keys added since it was written set to their defaults,
    so runs of one setting made by different library versions group together."""
    from curiosity_rl.training.config import ConfigError, config_from_dict, config_to_dict

    try:
        return config_to_dict(config_from_dict(config))
    except ConfigError:
        return config


def load_runs(root: str | Path) -> tuple[list[Run], list[str]]:
    """Every finished run under ``root``, and one line per thing left out (and why)."""
    import yaml

    root = Path(root)
    runs, left_out = [], []
    run_dirs = sorted({p.parent for p in root.rglob("config.yaml")})  # noqa: C414
    for run_dir in run_dirs:
        rel = run_dir.relative_to(root) if run_dir != root else Path(".")
        summary_path = run_dir / "summary.json"
        if not summary_path.is_file():
            left_out.append(f"`{rel}`: no summary.json (unfinished or crashed)")
            continue
        try:
            config = _with_defaults(yaml.safe_load((run_dir / "config.yaml").read_text()) or {})
            summary = json.loads(summary_path.read_text())
            float(summary["final_eval_return_mean"])
        except Exception as exc:  # noqa: BLE001 - any unreadable run is reported, not fatal
            left_out.append(f"`{rel}`: unreadable config.yaml or summary.json ({type(exc).__name__}: {exc})")
            continue
        curve = train_curve = (np.array([]), np.array([]))
        if (run_dir / "metrics.csv").is_file():
            try:
                curve, train_curve = _read_curves(run_dir / "metrics.csv", ("eval_return", "train_return"))
            except Exception as exc:  # noqa: BLE001
                left_out.append(f"`{rel}`: metrics.csv unreadable ({type(exc).__name__}); final score kept, no curve")
        else:
            left_out.append(f"`{rel}`: no metrics.csv; final score kept, no curve")
        runs.append(Run(run_dir, config, summary, curve, train_curve))
    for log in sorted(root.rglob("train.log")):
        if not (log.parent / "config.yaml").is_file():
            lines = [ln.strip() for ln in log.read_text(errors="replace").splitlines() if ln.strip()]
            why = lines[-1] if lines else "empty log"
            why = why.split("not started: ", 1)[-1]
            left_out.append(f"`{log.parent.relative_to(root)}`: never started ({why[:200]})")
    return runs, left_out


def group_runs(runs: list[Run]) -> dict[tuple[str, str], Group]:
    """Groups keyed by (task, algorithm label)."""
    by_variant: dict[str, list[dict]] = {}
    for r in runs:
        by_variant.setdefault(variant_label(r.config), []).append(_relevant(r.config))
    varying: dict[str, list[str]] = {}
    for label, configs in by_variant.items():
        keys = sorted({k for c in configs for k in c})
        varying[label] = [k for k in keys if len({json.dumps(c.get(k), sort_keys=True) for c in configs}) > 1]
    groups: dict[tuple[str, str], Group] = {}
    for r in runs:
        base = variant_label(r.config)
        rel = _relevant(r.config)
        extra = ", ".join(f"{k}={json.dumps(rel.get(k))}" for k in varying[base])
        label = f"{base} [{extra}]" if extra else base
        groups.setdefault((r.task, label), Group(r.task, label)).runs.append(r)
    for g in groups.values():
        g.runs.sort(key=lambda r: r.seed)
    return groups


def _algo_order(labels) -> list[str]:
    def key(label: str):
        base = label.split(" [")[0]
        return (_ORDER.index(base) if base in _ORDER else len(_ORDER), label)

    return sorted(set(labels), key=key)


# --------------------------------------------------------------------------- statistics
class _seeded_numpy:
    """rliable 1.2's StratifiedBootstrap draws its resamples from numpy's global RNG
    (``np.random.choice``) and ignores ``random_state``; seed that RNG for the bootstrap
    and restore the caller's state afterwards, so every CI is reproducible."""

    def __init__(self, seed: int):
        self.seed = seed

    def __enter__(self):
        self._state = np.random.get_state()
        np.random.seed(self.seed)

    def __exit__(self, *exc):
        np.random.set_state(self._state)


def _iqm_ci(score_dict: dict[str, np.ndarray], reps: int, seed: int = 0) -> dict[str, tuple[float, float, float]]:
    """IQM and its 95% stratified-bootstrap CI per key (``scores``: (runs, tasks))."""
    from rliable import library as rly
    from rliable import metrics

    out = {}
    for key, scores in score_dict.items():
        with warnings.catch_warnings():  # arch's deprecation notice about RandomState
            warnings.simplefilter("ignore", FutureWarning)
            with _seeded_numpy(seed):
                point, ci = rly.get_interval_estimates(
                    {key: scores}, lambda x: np.array([metrics.aggregate_iqm(x)]), reps=reps,
                    random_state=np.random.RandomState(seed))
        out[key] = (float(point[key][0]), float(ci[key][0, 0]), float(ci[key][1, 0]))
    return out


def _mean_ci_curve(values: np.ndarray, reps: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over runs and 95% stratified-bootstrap CI of it; ``values``: (runs, tasks, points)."""
    from rliable import library as rly

    mean = values.mean(axis=(0, 1))
    if values.shape[0] < 2:
        return mean, mean.copy(), mean.copy()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        with _seeded_numpy(seed):
            _, ci = rly.get_interval_estimates({"x": values}, lambda x: x.mean(axis=(0, 1)), reps=reps,
                                               random_state=np.random.RandomState(seed))
    return mean, ci["x"][0], ci["x"][1]


def _group_curve(group: Group, notes: list[str]) -> tuple[np.ndarray, np.ndarray] | None:
    """(frames, returns (runs, points)) on the first run's evaluation frames, truncated at the
    shortest run's last evaluation; runs are interpolated linearly onto it."""
    curves = [r.curve for r in group.runs if len(r.curve[0])]
    if len(curves) < len(group.runs):
        notes.append(f"{group.task} / {group.algorithm}: {len(group.runs) - len(curves)} run(s) without "
                     "evaluation rows in metrics.csv left out of the curve")
    if not curves:
        return None
    end = min(f[-1] for f, _ in curves)
    start = max(f[0] for f, _ in curves)
    grid = np.unique(np.concatenate([f for f, _ in curves]))
    grid = grid[(grid >= start) & (grid <= end)]
    if len(grid) == 0:
        return None
    longest = max(f[-1] for f, _ in curves)
    if longest > end:
        notes.append(f"{group.task} / {group.algorithm}: curve truncated at {end:,.0f} frames (the shortest run); "
                     f"evaluations up to {longest:,.0f} frames of longer runs left out")
    values = np.stack([np.interp(grid, f, v) for f, v in curves])
    return grid, values


# --------------------------------------------------------------------------- plots
def _fmt_frames(x, _pos=None) -> str:
    if abs(x) >= 1e6:
        return f"{x / 1e6:g}M"
    if abs(x) >= 1e3:
        return f"{x / 1e3:g}k"
    return f"{x:g}"


def _style(label: str, index: int) -> dict:
    if label.split(" [")[0] == _BASELINE:
        return dict(color="black", linestyle=":", linewidth=2.2)
    return dict(color=_COLORS[index % len(_COLORS)], linestyle="-", linewidth=1.8)


def _plot(curves: list[tuple[str, np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]], title: str,
          ylabel: str, path: Path, threshold: float | None = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter

    fig, ax = plt.subplots(figsize=(8, 5), dpi=100, layout="constrained")
    for i, (label, x, mean, lo, hi, n) in enumerate(curves):
        style = _style(label, i)
        ax.plot(x, mean, label=f"{label} (n={n})", marker="o" if len(x) == 1 else None, **style)
        if n > 1:
            ax.fill_between(x, lo, hi, color=style["color"], alpha=0.15 if label == _BASELINE else 0.2, linewidth=0)
    if threshold is not None:
        ax.axhline(threshold, color="grey", linestyle="--", linewidth=1.2, label=f"success threshold ({threshold:g})")
    ax.set_title(title, fontsize=12)
    ax.set_xlabel("environment frames (steps)")
    ax.set_ylabel(ylabel)
    ax.xaxis.set_major_formatter(FuncFormatter(_fmt_frames))
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=9, framealpha=0.9)
    fig.savefig(path)
    plt.close(fig)


def _safe_name(text: str) -> str:
    import re

    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_")


# --------------------------------------------------------------------------- the report
def _fmt(x: float | None, digits: int = 1) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "—"
    return f"{x:,.{digits}f}"


def _first_at_or_above(curve: tuple[np.ndarray, np.ndarray], threshold: float) -> int | None:
    frames, values = curve
    hits = np.nonzero(np.asarray(values) >= threshold)[0]
    return int(frames[hits[0]]) if len(hits) else None


def first_success(run: Run, threshold: float) -> int | None:
    """Frames at the first evaluation whose mean return is >= ``threshold`` (the final
    evaluation counts, at the run's last frame); None if the run never got there."""
    first = _first_at_or_above(run.curve, threshold)
    if first is None and run.final >= threshold:
        frames = run.curve[0]
        return int(run.summary.get("frames", frames[-1] if len(frames) else 0))
    return first


def first_train_success(run: Run, threshold: float) -> int | None:
    """Frames at the end of the first iteration whose finished training episodes (the
    collecting policy's, stochastic, extrinsic return) averaged >= ``threshold``; None if none."""
    return _first_at_or_above(run.train_curve, threshold)


def parse_success(items: list[str]) -> dict[str, float]:
    """``["cartpole-swingup_sparse=600", ...]`` -> ``{"cartpole-swingup_sparse": 600.0}``."""
    out = {}
    for item in items:
        task, sep, value = item.rpartition("=")
        try:
            if not sep or not task:
                raise ValueError
            out[task] = float(value)
        except ValueError:
            raise ValueError(f"--success {item!r}: expected TASK=THRESHOLD, e.g. cartpole-swingup_sparse=600") from None
    return out


def build_report(root: str | Path, out: str | Path | None = None, reps: int = 50_000,
                 curve_reps: int = 2_000, success: dict[str, float] | None = None) -> dict:
    """Write ``report.md``, ``report.csv`` and PNGs into ``out`` (default ``root``).

    ``success`` maps a task to its success threshold (sparse-reward tasks): the rows gain
    ``success_threshold``, ``success_rate``, ``n_success`` and ``frames_to_success`` (per seed,
    "-" for a seed that never succeeded) and report.md a success table.

    Returns ``{"rows": [...csv rows as dicts...], "left_out": [...], "pngs": [...], "md": path, "csv": path}``.
    """
    root = Path(root)
    out = Path(out) if out is not None else root
    out.mkdir(parents=True, exist_ok=True)
    success = dict(success or {})
    runs, left_out = load_runs(root)
    if not runs:
        raise FileNotFoundError(f"no finished run (a folder with config.yaml and summary.json) under {root}")
    groups = group_runs(runs)
    tasks = sorted({t for t, _ in groups})
    algos = _algo_order(a for _, a in groups)
    notes: list[str] = []

    # ---- final scores per task x algorithm
    iqm = _iqm_ci({key: g.scores[:, None] for key, g in groups.items()}, reps)
    rows = []
    for task in tasks:
        base = groups.get((task, _BASELINE))
        for algo in algos:
            g = groups.get((task, algo))
            if g is None:
                continue
            s = g.scores
            point, lo, hi = iqm[(task, algo)]
            improvement = None
            if algo.startswith("Dual TRPO") and base is not None and base.scores.mean() != 0:
                improvement = 100.0 * (s.mean() - base.scores.mean()) / abs(base.scores.mean())
            rows.append({
                "task": task, "algorithm": algo, "n_seeds": len(s),
                "seeds": " ".join(str(r.seed) for r in g.runs),
                "frames": int(min(r.summary.get("frames", 0) for r in g.runs)),
                "mean": float(s.mean()), "std": float(s.std(ddof=1)) if len(s) > 1 else float("nan"),
                "iqm": point, "iqm_ci_low": lo, "iqm_ci_high": hi,
                "improvement_over_trpo_pct": improvement,
                "eval_episodes": int(min(r.summary.get("final_eval_episodes", 0) for r in g.runs)),
            })
            if task in success:
                firsts = [first_success(r, success[task]) for r in g.runs]
                hit = [f for f in firsts if f is not None]
                rows[-1].update({
                    "success_threshold": success[task], "n_success": len(hit), "success_rate": len(hit) / len(firsts),
                    "frames_to_success": " ".join("-" if f is None else str(f) for f in firsts),
                    "median_frames_to_success": float(np.median(hit)) if hit else None,
                    "n_train_success": sum(first_train_success(r, success[task]) is not None for r in g.runs),
                })
    seed_counts = {(r["task"], r["algorithm"]): r["n_seeds"] for r in rows}
    for task in sorted(set(success) - set(tasks)):
        notes.append(f"--success {task}: no run on this task")
    for algo in algos:
        counts = [seed_counts.get((t, algo)) for t in tasks]
        if any(c is None for c in counts):
            missing = [t for t, c in zip(tasks, counts) if c is None]
            notes.append(f"{algo}: no finished run on {', '.join(missing)}")
    per_task_counts = {}
    for (task, algo), n in seed_counts.items():
        per_task_counts.setdefault(algo, set()).add(n)
    for algo, counts in per_task_counts.items():
        if len(counts) > 1:
            notes.append(f"{algo}: unequal seed counts across tasks ({', '.join(str(c) for c in sorted(counts))})")

    # ---- per-task normalisation (for the aggregate)
    bounds = {}
    for task in tasks:
        values = [v for (t, _), g in groups.items() if t == task for r in g.runs
                  for v in (*r.curve[1].tolist(), r.final)]
        bounds[task] = (min(values), max(values))

    def normalise(task: str, x):
        lo, hi = bounds[task]
        return (np.asarray(x, dtype=float) - lo) / (hi - lo) if hi > lo else np.zeros_like(np.asarray(x, float))

    aggregate = {}
    for algo in algos:
        ts = [t for t in tasks if (t, algo) in groups]
        n = min(len(groups[(t, algo)].runs) for t in ts)
        dropped = sum(len(groups[(t, algo)].runs) - n for t in ts)
        if dropped:
            notes.append(f"aggregate / {algo}: {dropped} run(s) beyond the {n} lowest seeds per task left out "
                         "(the stratified bootstrap needs the same number of runs on every task)")
        scores = np.stack([normalise(t, groups[(t, algo)].scores[:n]) for t in ts], axis=1)  # (runs, tasks)
        point, lo, hi = _iqm_ci({algo: scores}, reps)[algo]
        aggregate[algo] = {"tasks": ts, "n": n, "iqm": point, "lo": lo, "hi": hi}

    # ---- learning curves
    pngs = []
    task_curves: dict[tuple[str, str], tuple[np.ndarray, np.ndarray]] = {}
    for task in tasks:
        curves = []
        for algo in algos:
            g = groups.get((task, algo))
            if g is None:
                continue
            gc = _group_curve(g, notes)
            if gc is None:
                continue
            task_curves[(task, algo)] = gc
            x, values = gc
            mean, lo, hi = _mean_ci_curve(values[:, None, :], curve_reps)
            curves.append((algo, x, mean, lo, hi, values.shape[0]))
        if curves:
            path = out / f"curves_{_safe_name(task)}.png"
            _plot(curves, f"{task}: deterministic evaluation return (mean, 95% CI over seeds)",
                  "episode return (extrinsic reward)", path, threshold=success.get(task))
            pngs.append(path)
    agg_curves = []
    for algo in algos:
        keys = [(t, algo) for t in tasks if (t, algo) in task_curves]
        if not keys:
            continue
        end = min(task_curves[k][0][-1] for k in keys)
        start = max(task_curves[k][0][0] for k in keys)
        if end < start:
            continue
        grid = np.linspace(start, end, 50) if end > start else np.array([start])
        n = min(task_curves[k][1].shape[0] for k in keys)
        values = np.stack([np.stack([np.interp(grid, task_curves[k][0], normalise(k[0], row))
                                     for row in task_curves[k][1][:n]]) for k in keys], axis=1)  # (runs, tasks, points)
        mean, lo, hi = _mean_ci_curve(values, curve_reps)
        label = algo if len(keys) == len(tasks) else f"{algo} [{len(keys)} of {len(tasks)} tasks]"
        agg_curves.append((label, grid, mean, lo, hi, n))
    if agg_curves:
        path = out / "curves_aggregate.png"
        _plot(agg_curves, f"All tasks ({len(tasks)}): min-max normalised evaluation return (mean, 95% CI)",
              "normalised return (0 = task's lowest, 1 = highest seen)", path)
        pngs.append(path)

    # ---- report.csv
    csv_path = out / "report.csv"
    columns = ["task", "algorithm", "n_seeds", "seeds", "frames", "eval_episodes", "mean", "std", "iqm",
               "iqm_ci_low", "iqm_ci_high", "improvement_over_trpo_pct"]
    if success:
        columns += ["success_threshold", "n_success", "success_rate", "median_frames_to_success", "frames_to_success",
                    "n_train_success"]
    with open(csv_path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        for r in rows:
            writer.writerow({k: ("" if isinstance(v, float) and not math.isfinite(v) else
                                 "" if v is None else (round(v, 4) if isinstance(v, float) else v))
                             for k, v in ((c, r.get(c)) for c in columns)})

    # ---- report.md
    by = {(r["task"], r["algorithm"]): r for r in rows}
    duals = [a for a in algos if a.startswith("Dual TRPO")]
    lines = [f"# Results: `{root}`", "",
             f"{len(runs)} finished runs, {len(tasks)} task(s), {len(algos)} algorithm(s); generated "
             f"{time.strftime('%Y-%m-%d %H:%M')} by `scripts/report.py`. Scores are the final deterministic "
             "evaluation's mean extrinsic return of each seed (`summary.json`).", "",
             "## Mean episodic extrinsic return (the report's Table 6.1)", ""]
    header = ["task", *algos, *[f"% improvement of {d} over {_BASELINE}" for d in duals]]
    lines += ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    for task in tasks:
        cells = [task] + [_fmt(by[(task, a)]["mean"]) if (task, a) in by else "—" for a in algos]
        for d in duals:
            imp = by.get((task, d), {}).get("improvement_over_trpo_pct")
            cells.append("—" if imp is None else f"{imp:+.1f}%")
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "## Per task and algorithm", "",
              "| task | algorithm | seeds (n) | frames | mean ± std | IQM [95% CI] |", "| --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        lines.append(f"| {r['task']} | {r['algorithm']} | {r['seeds']} ({r['n_seeds']}) | {r['frames']:,} | "
                     f"{_fmt(r['mean'])} ± {_fmt(r['std'])} | {_fmt(r['iqm'])} [{_fmt(r['iqm_ci_low'])}, "
                     f"{_fmt(r['iqm_ci_high'])}] |")
    if success:
        lines += ["", "## Success on sparse-reward tasks", "",
                  "A seed succeeds when any deterministic evaluation (during training or the final one) reaches the "
                  "task's threshold; frames to first success are per seed in seed order (- = never). The last "
                  "column counts seeds whose *training* episodes (the collecting policy, sampling its actions; "
                  "Dual TRPO's exploration policy) ever averaged the threshold within one iteration.", "",
                  "| task | threshold | algorithm | seeds succeeded | median frames to success | frames to first success "
                  "| seeds whose training episodes reached it |",
                  "| --- | --- | --- | --- | --- | --- | --- |"]
        for r in rows:
            if "success_threshold" in r:
                med = r["median_frames_to_success"]
                lines.append(f"| {r['task']} | {r['success_threshold']:g} | {r['algorithm']} | {r['n_success']} of "
                             f"{r['n_seeds']} | {'—' if med is None else f'{med:,.0f}'} | {r['frames_to_success']} | "
                             f"{r['n_train_success']} of {r['n_seeds']} |")
    lines += ["", "## Aggregate over tasks", "",
              "IQM of min-max normalised final scores (per task, 0 = the lowest and 1 = the highest evaluation "
              "return seen on it in any run), 95% CI stratified over tasks.", "",
              "| algorithm | tasks | seeds per task | IQM [95% CI] |", "| --- | --- | --- | --- |"]
    for algo, a in aggregate.items():
        lines.append(f"| {algo} | {len(a['tasks'])} | {a['n']} | {_fmt(a['iqm'], 3)} [{_fmt(a['lo'], 3)}, "
                     f"{_fmt(a['hi'], 3)}] |")
    lines += ["", "## Learning curves", "",
              "Mean over seeds of the deterministic evaluation return, shaded: 95% stratified-bootstrap CI of the "
              "mean; dotted black: the TRPO baseline.", ""]
    lines += [f"![{p.stem}]({p.name})" for p in pngs]
    lines += ["", "## Left out", ""]
    lines += [f"- {x}" for x in [*left_out, *notes]] or ["- nothing: every run was used in full"]
    lines += ["", "## Method", "",
              f"- std: sample standard deviation over seeds (ddof=1; — for one seed). IQM: mean of the middle 50% "
              f"of seeds' scores; CI: percentile stratified bootstrap, {reps:,} replications (curves: {curve_reps:,}), "
              "`rliable` (Agarwal et al., 2021).",
              f"- % improvement: 100 · (mean(Dual) − mean({_BASELINE})) / |mean({_BASELINE})|, as in Table 6.1.",
              "- A group's curve is linearly interpolated onto the union of its runs' evaluation frames and stops at "
              "the shortest run's last evaluation.", ""]
    md_path = out / "report.md"
    md_path.write_text("\n".join(lines))
    return {"rows": rows, "left_out": left_out + notes, "pngs": pngs, "md": md_path, "csv": csv_path,
            "aggregate": aggregate}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="report.py", description="Tables and learning curves from run directories.")
    p.add_argument("root", help="directory holding run directories (e.g. a sweep's --out)")
    p.add_argument("--out", default=None, help="where to write report.md/csv and PNGs (default: ROOT)")
    p.add_argument("--reps", type=int, default=50_000, help="bootstrap replications for the IQM CIs (default 50000)")
    p.add_argument("--curve-reps", type=int, default=2_000, help="bootstrap replications per curve point (default 2000)")
    p.add_argument("--success", nargs="*", default=[], metavar="TASK=THRESHOLD",
                   help="success thresholds of sparse-reward tasks, e.g. cartpole-swingup_sparse=600 "
                        "MountainCarContinuous-v0=90: adds success rate and frames to first success")
    args = p.parse_args(argv)
    from curiosity_rl.extras import missing

    if (problem := missing("scripts/report.py", "rliable", "matplotlib")) is not None:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    try:
        success = parse_success(args.success)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if not Path(args.root).is_dir():
        print(f"error: {args.root}: not a directory", file=sys.stderr)
        return 2
    try:
        result = build_report(args.root, args.out, reps=args.reps, curve_reps=args.curve_reps, success=success)
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {result['md']}, {result['csv']} and {len(result['pngs'])} PNG(s); "
          f"{len(result['left_out'])} item(s) left out (listed in report.md)")
    return 0
