"""Multi-seed sweeps: the cross product of a grid of dotted overrides and seeds, on Ray.

(Slightly over 400 lines: the grid parser, the Ray task, and the skip/resume/failure report
form one command-line job and are read together.)

    python scripts/sweep.py --config configs/dual_walker.yaml --seeds 5 \\
        --grid algorithm=trpo,trpo_exp,dual_trpo env.name=Hopper-v5,Walker2d-v5 --out runs/sweep1

Each trial is one ``scripts/train.py`` process (the same code path, the same run directory:
``OUT/<algorithm>_<env>[_<key>=<value>...]_s<seed>/``), its output in ``RUN_DIR/train.log``.
Trials are plain Ray tasks that each start that process:

* no ``--address``: a local Ray instance with ``--num-cpus`` CPUs (default: all cores), no
  dashboard, no usage statistics (works offline); ``--cpus-per-trial`` (default 1) gives one
  trial per core;
* ``--address HOST:PORT`` (or ``auto``): joins an existing cluster unchanged. Every node
  needs this package installed at the same path and ``--out`` on a shared filesystem.

Rerunning the same command skips trials whose ``summary.json`` exists and resumes those with
a ``checkpoints/last.pt`` (``train.py --resume``); a run directory whose ``config.yaml`` differs
from its trial's config (outside ``collector.total_frames``, ``eval.*``, ``logger.*``) holds
another experiment and is reported as failed, never skipped or resumed. A trial that fails (non-zero exit, or its
worker died) is reported with its reason and log and the others go on; the exit code is 0
when every trial succeeded, 1 when some failed, 2 for bad arguments. ``OUT/sweep.json``
records the last invocation and each trial's status.
"""
from __future__ import annotations

import argparse
import ctypes
import itertools
import json
import os
import re
import signal
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from curiosity_rl.training.atomic import atomic_write_text
from curiosity_rl.training.config import flatten_keys

__all__ = ["Trial", "TrialResult", "parse_grid", "split_values", "make_trials", "run_sweep", "main",
           "TRAIN_SCRIPT"]

TRAIN_SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "train.py"
_SUMMARY, _CHECKPOINT, _LOG = "summary.json", Path("checkpoints") / "last.pt", "train.log"


# --------------------------------------------------------------------------- planning
def split_values(text: str) -> list[str]:
    """Split ``a,b,[1,2]`` on the commas outside brackets: ``['a', 'b', '[1,2]']``.

    Examples:
        >>> split_values("trpo,dual_trpo")
        ['trpo', 'dual_trpo']
        >>> split_values("[32,32],[64,64]")
        ['[32,32]', '[64,64]']
    """
    out, depth, cur = [], 0, []
    for ch in text:
        if ch in "[{(":
            depth += 1
        elif ch in "]})":
            depth -= 1
        if ch == "," and depth == 0:
            out.append("".join(cur).strip())
            cur = []
        else:
            cur.append(ch)
    out.append("".join(cur).strip())
    return out


def parse_grid(items: list[str]) -> list[tuple[str, list[str]]]:
    """``["algorithm=trpo,dual_trpo", "env.name=Hopper-v5"]`` -> ``[(key, [values...]), ...]``."""
    grid, seen = [], set()
    for item in items:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*", key):
            raise ValueError(f"--grid {item!r}: expected key.sub=value1,value2,...")
        if key in ("seed", "output_dir"):
            raise ValueError(f"--grid {key}: set by the sweep (use --seeds / --out)")
        if key in seen:
            raise ValueError(f"--grid {key}: given twice")
        values = split_values(raw)
        if any(v == "" for v in values):
            raise ValueError(f"--grid {item!r}: empty value")
        if len(set(values)) != len(values):
            raise ValueError(f"--grid {item!r}: repeated value")
        seen.add(key)
        grid.append((key, values))
    return grid


@dataclass
class Trial:
    name: str
    seed: int
    cell: dict[str, str]  # grid key -> raw value
    run_dir: str
    overrides: list[str]  # every override of a fresh run, seed and output_dir included

    @property
    def log(self) -> str:
        return str(Path(self.run_dir) / _LOG)


@dataclass
class TrialResult:
    name: str
    status: str  # "done", "skipped", "failed"
    run_dir: str
    log: str
    reason: str = ""
    resumed: bool = False
    seconds: float = 0.0
    final_return: float | None = None


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.=+-]+", "_", text).strip("_") or "x"


def make_trials(grid: list[tuple[str, list[str]]], seeds: list[int], out: str | os.PathLike,
                fixed: list[str] = (), default_algorithm: str = "trpo", default_env: str = "Hopper-v5") -> list[Trial]:
    """The cross product of ``grid`` and ``seeds``; run directory names follow train.py's
    ``{algorithm}_{env}_s{seed}`` with the other grid values in between."""
    keys = [k for k, _ in grid]
    trials, names = [], set()
    for values in itertools.product(*[v for _, v in grid]) if grid else [()]:
        cell = dict(zip(keys, values))
        parts = [cell.get("algorithm", default_algorithm), cell.get("env.name", default_env)]
        parts += [f"{k}={v}" for k, v in cell.items() if k not in ("algorithm", "env.name")]
        base = "_".join(_safe(p) for p in parts)
        for seed in seeds:
            name = f"{base}_s{seed}"
            if name in names:
                raise ValueError(f"two grid cells map to the same run directory name {name!r}")
            names.add(name)
            run_dir = str(Path(out) / name)
            overrides = [*fixed, *(f"{k}={v}" for k, v in cell.items()), f"seed={seed}", f"output_dir={run_dir}"]
            trials.append(Trial(name, seed, cell, run_dir, overrides))
    return trials


def _check_keys(keys: list[str]) -> None:
    from curiosity_rl.training.config import Config, config_to_dict

    known = flatten_keys(config_to_dict(Config()))
    for key in keys:
        if key not in known:
            import difflib

            match = difflib.get_close_matches(key, list(known), n=1)
            hint = f" (did you mean '{match[0]}'?)" if match else ""
            raise ValueError(f"--grid {key}: unknown config key{hint}")


def _resume_overridable(key: str) -> bool:
    from curiosity_rl.training.config import RESUME_OVERRIDABLE

    return any(key == k or (k.endswith(".") and key.startswith(k)) for k in RESUME_OVERRIDABLE)


def _plan(trial: Trial, config: str | None) -> tuple[str, list[str], str]:
    """``("skip" | "resume" | "fresh" | "fail", train.py arguments, note)`` for one trial."""
    run_dir = Path(trial.run_dir)
    has_summary, has_ckpt = (run_dir / _SUMMARY).is_file(), (run_dir / _CHECKPOINT).is_file()
    if not (has_summary or has_ckpt):
        from curiosity_rl.training.config import ConfigError, load_config

        try:  # an invalid grid cell fails here, at no cost, with train.py's message
            load_config(config, trial.overrides)
        except ConfigError as exc:
            return "fail", [], f"invalid config: {exc}"
        args = ([] if config is None else ["--config", config]) + trial.overrides
        return "fresh", args, ""
    # compare the saved config with the one this sweep asks for
    diff, wanted = None, None
    saved_path = run_dir / "config.yaml"
    try:
        import yaml

        from curiosity_rl.training.config import config_from_dict, config_to_dict, load_config

        wanted = flatten_keys(config_to_dict(load_config(config, trial.overrides)))
        # typed as train.py --resume reads it: a key added to the schema after the run was made
        # takes its default, which reproduces what the run did (every new option's default is the
        # old behaviour), so it is not a difference
        saved = flatten_keys(config_to_dict(config_from_dict(yaml.safe_load(saved_path.read_text()) or {})))
        diff = next((k for k in wanted if k != "output_dir" and not _resume_overridable(k)
                     and saved.get(k) != wanted[k]), None)
    except Exception:  # noqa: BLE001 - train.py --resume will say what is wrong
        pass
    if diff:  # another experiment lives there: never skip or resume it as if it were this one
        return "fail", [], (f"{saved_path} differs from this sweep's config at {diff}; use another --out "
                            f"or delete {run_dir} to rerun it")
    if has_summary:
        return "skip", [], ""
    extra = [] if wanted is None else [f"{k}={json.dumps(v)}" for k, v in wanted.items()
                                       if _resume_overridable(k) and not k.startswith("logger.wandb")]
    return "resume", ["--resume", str(run_dir), *extra], ""


# --------------------------------------------------------------------------- one trial (a Ray task)
def _die_with_parent() -> None:  # the train.py process ends if its Ray worker dies
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except OSError:
        pass


def _last_line(log: Path) -> str:
    try:
        lines = [ln.strip() for ln in log.read_text(errors="replace").splitlines() if ln.strip()]
    except OSError:
        return "no log"
    return lines[-1][:300] if lines else "empty log"


def run_trial(name: str, run_dir: str, args: list[str], resumed: bool) -> dict:
    """Run ``train.py ARGS`` with its output appended to ``RUN_DIR/train.log``; returns a
    :class:`TrialResult` as a dict. This is what each Ray task executes."""
    run_dir_p = Path(run_dir)
    run_dir_p.mkdir(parents=True, exist_ok=True)
    log = run_dir_p / _LOG
    cmd = [sys.executable, str(TRAIN_SCRIPT), *args]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    env.setdefault("MUJOCO_GL", "egl")
    start = time.time()
    with open(log, "a") as fh:
        fh.write(f"\n=== {time.strftime('%Y-%m-%d %H:%M:%S')} on {os.uname().nodename}: "
                 f"{' '.join(cmd)}\n")
        fh.flush()
        proc = subprocess.run(cmd, stdout=fh, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                              env=env, preexec_fn=_die_with_parent)
    seconds = round(time.time() - start, 1)
    summary = run_dir_p / _SUMMARY
    if proc.returncode == 0 and summary.is_file():
        ret = json.loads(summary.read_text()).get("final_eval_return_mean")
        return asdict(TrialResult(name, "done", run_dir, str(log), resumed=resumed, seconds=seconds,
                                  final_return=ret))
    reason = f"exit code {proc.returncode}: {_last_line(log)}"
    return asdict(TrialResult(name, "failed", run_dir, str(log), reason=reason, resumed=resumed, seconds=seconds))


# --------------------------------------------------------------------------- the sweep
@dataclass
class _Progress:
    total: int
    done: int = 0
    skipped: int = 0
    failed: int = 0
    running: int = 0
    started: float = field(default_factory=time.time)

    def line(self) -> str:
        queued = self.total - self.done - self.failed - self.running
        return (f"[sweep] {self.done}/{self.total} done ({self.skipped} skipped) | {self.running} running | "
                f"{self.failed} failed | {queued} queued | {time.time() - self.started:.0f} s")


def _init_ray(address: str | None, num_cpus: int | None):
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no phoning home; works offline
    import ray

    kwargs = dict(include_dashboard=False, log_to_driver=False, logging_level="ERROR",
                  configure_logging=True, ignore_reinit_error=True)
    if address:
        try:
            ray.init(address=address, **kwargs)
        except (ConnectionError, RuntimeError) as exc:
            raise ValueError(f"--address {address}: cannot join the Ray cluster ({str(exc).splitlines()[0]})") from None
    else:
        # "local": always a new instance, never a cluster that `ray start` left on this machine
        ray.init(address="local", num_cpus=num_cpus or os.cpu_count() or 1, **kwargs)
    return ray


def run_sweep(config: str | None, grid: list[tuple[str, list[str]]], seeds: list[int], out: str | os.PathLike,
              fixed: list[str] = (), address: str | None = None, num_cpus: int | None = None,
              cpus_per_trial: float = 1.0, progress_every: float = 30.0, print_fn=print) -> list[TrialResult]:
    """Run (or resume) a sweep; returns one :class:`TrialResult` per trial.

    Raises:
        ValueError / ConfigError: bad grid, unknown key, or an invalid base config.
    """
    from curiosity_rl.training.config import load_config

    _check_keys([k for k, _ in grid])
    fixed = ["logger.progress_bar=false", *fixed]  # no tqdm bars in the logs
    base = load_config(config, fixed)  # the config file and --set overrides must be valid
    out = Path(out)
    trials = make_trials(grid, seeds, out, fixed, base.algorithm, base.env.name)
    out.mkdir(parents=True, exist_ok=True)

    results: dict[str, TrialResult] = {}
    todo: list[tuple[Trial, list[str], bool]] = []
    messages: list[str] = []
    for trial in trials:
        action, args, note = _plan(trial, config)
        if action == "skip":
            results[trial.name] = TrialResult(trial.name, "skipped", trial.run_dir, trial.log)
        elif action == "fail":
            Path(trial.run_dir).mkdir(parents=True, exist_ok=True)
            with open(trial.log, "a") as fh:
                fh.write(f"\n=== {time.strftime('%Y-%m-%d %H:%M:%S')} sweep.py: not started: {note}\n")
            results[trial.name] = TrialResult(trial.name, "failed", trial.run_dir, trial.log, reason=note)
            messages.append(f"[sweep] FAILED {trial.name}: {note} (log: {trial.log})")
        else:
            todo.append((trial, args, action == "resume"))
    progress = _Progress(total=len(trials), done=sum(r.status == "skipped" for r in results.values()),
                         skipped=sum(r.status == "skipped" for r in results.values()),
                         failed=sum(r.status == "failed" for r in results.values()))
    print_fn(f"[sweep] {len(trials)} trials in {out}: {progress.skipped} finished already (skipped), "
             f"{sum(r for *_, r in todo)} to resume, {sum(not r for *_, r in todo)} to start"
             + (f", {progress.failed} not startable" if progress.failed else ""))
    for message in messages:
        print_fn(message)

    def record() -> None:
        state = {"config": config, "grid": {k: v for k, v in grid}, "seeds": seeds, "set": list(fixed),
                 "trials": [asdict(results[t.name]) if t.name in results else
                            {"name": t.name, "status": "pending", "run_dir": t.run_dir, "log": t.log}
                            for t in trials]}
        atomic_write_text(out / "sweep.json", json.dumps(state, indent=2) + "\n")

    if todo:
        ray = _init_ray(address, num_cpus)
        try:
            remote = ray.remote(run_trial).options(num_cpus=cpus_per_trial, max_retries=0)
            in_flight: dict = {}
            last_print, changed = 0.0, True
            while todo or in_flight:
                cpus = ray.cluster_resources().get("CPU", 0.0)
                capacity = max(1, int(cpus // cpus_per_trial)) if cpus >= cpus_per_trial else 1
                while todo and len(in_flight) < capacity:
                    trial, args, resumed = todo.pop(0)
                    in_flight[remote.remote(trial.name, trial.run_dir, args, resumed)] = trial
                    print_fn(f"[sweep] {'resume' if resumed else 'start'} {trial.name}")
                progress.running = len(in_flight)
                if changed or time.time() - last_print >= progress_every:
                    print_fn(progress.line())
                    last_print, changed = time.time(), False
                ready, _ = ray.wait(list(in_flight), num_returns=1, timeout=progress_every)
                for ref in ready:
                    trial = in_flight.pop(ref)
                    try:
                        result = TrialResult(**ray.get(ref))
                    except Exception as exc:  # noqa: BLE001 - the worker died (OOM, node lost, ...)
                        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
                        result = TrialResult(trial.name, "failed", trial.run_dir, trial.log,
                                             reason=f"Ray task failed: {first[:300]}")
                    results[trial.name] = result
                    if result.status == "done":
                        progress.done += 1
                        print_fn(f"[sweep] done {trial.name} in {result.seconds:.0f} s: final return "
                                 f"{result.final_return:.1f}")
                    else:
                        progress.failed += 1
                        print_fn(f"[sweep] FAILED {trial.name}: {result.reason} (log: {result.log})")
                    changed = True
                    record()
        finally:
            ray.shutdown()
    progress.running = 0
    record()
    print_fn(progress.line())
    ordered = [results[t.name] for t in trials]
    failed = [r for r in ordered if r.status == "failed"]
    if failed:
        print_fn(f"[sweep] {len(failed)} of {len(ordered)} trials failed:")
        for r in failed:
            print_fn(f"  {r.name}: {r.reason}\n    log: {r.log}")
    return ordered


def _parse_seeds(text: str, offset: int) -> list[int]:
    if "," in text:
        seeds = [int(s) for s in text.split(",") if s.strip()]
    else:
        seeds = list(range(offset, offset + int(text)))
    if not seeds or any(s < 0 for s in seeds) or len(set(seeds)) != len(seeds):
        raise ValueError(f"--seeds {text!r}: expected a count N >= 1 or distinct seeds like 0,3,7")
    return seeds


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sweep.py", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", metavar="PATH", default=None, help="base YAML config of every trial")
    p.add_argument("--grid", nargs="*", default=[], metavar="key=v1,v2",
                   help="dotted keys and their values; the sweep runs the cross product")
    p.add_argument("--seeds", default="1", metavar="N|S1,S2",
                   help="N seeds (--seed-offset .. +N-1) or an explicit comma list (default 1)")
    p.add_argument("--seed-offset", type=int, default=0, help="first seed when --seeds is a count")
    p.add_argument("--set", nargs="*", default=[], metavar="key=value", dest="fixed",
                   help="overrides applied to every trial (e.g. collector.total_frames=200000)")
    p.add_argument("--out", required=True, metavar="DIR", help="sweep directory; one run directory per trial")
    p.add_argument("--address", default=None,
                   help="join an existing Ray cluster (HOST:PORT or 'auto'); default: start a local one")
    p.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local Ray instance (default: all cores)")
    p.add_argument("--cpus-per-trial", type=float, default=1.0, help="Ray CPUs reserved per trial (default 1)")
    p.add_argument("--progress-every", type=float, default=30.0, metavar="S",
                   help="print the progress line at least every S seconds (default 30)")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from curiosity_rl.extras import missing

    if (problem := missing("scripts/sweep.py", "ray")) is not None:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    from curiosity_rl.training.config import ConfigError

    try:
        if args.cpus_per_trial <= 0:
            raise ValueError("--cpus-per-trial must be > 0")
        grid = parse_grid(args.grid)
        seeds = _parse_seeds(args.seeds, args.seed_offset)
        results = run_sweep(args.config, grid, seeds, args.out, fixed=args.fixed, address=args.address,
                            num_cpus=args.num_cpus, cpus_per_trial=args.cpus_per_trial,
                            progress_every=args.progress_every, print_fn=lambda s: print(s, flush=True))
    except (ValueError, ConfigError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 1 if any(r.status == "failed" for r in results) else 0
