"""Our TRPO against sb3-contrib's TRPO, side by side (about 510 lines: two implementations' runners,
the zoo's hyperparameters and the table, which one command reproduces).

    python -m benchmarks.peers --budget 100k                        # ours + sb3 defaults, seeds 0 1 2, 8 tasks
    python -m benchmarks.peers --budget 100k --sides sb3_zoo        # the zoo-tuned side (5 tasks it tunes)
    python -m benchmarks.peers --budget 1M --sides ours sb3 sb3_zoo
    python -m benchmarks.peers --budget 100k --table                # only (re)write the table
    python -m benchmarks.peers --tag 100k_std-0.5 --table --against 100k  # an ours-only ablation
                                                                    # against tag 100k's sb3 runs
    python -m benchmarks.peers --tag tiny --frames 4096 --tasks Hopper-v5 --seeds 0 \\
        --sb3-set n_steps=512                                       # what tests/test_peers.py runs
    python -m benchmarks.peers --tag sparse_cartpole_heldout_3M --frames 3006464 --sides sb3 \\
        --tasks cartpole-swingup_sparse --sb3-action-repeat 4 --seeds 10  # a dm-control task, action repeat 4

Sides (``--sides``):

* ``ours``     ``scripts/train.py --config configs/base.yaml env.name=<task> seed=<s>
               collector.total_frames=<N> ...`` in a subprocess: configs/base.yaml's generic
               defaults, only the task changed (``eval.every_frames=<N>`` so only the final
               evaluation runs; it does not change training). Its ``summary.json`` gives the
               frames trained and the final evaluation.
* ``sb3``      ``sb3_contrib.TRPO("MlpPolicy", env, seed=s)`` with sb3-contrib's defaults on one
               env (``make_vec_env(task, n_envs=1, seed=s)``), no normalisation.
* ``sb3_zoo``  rl-baselines3-zoo's tuned TRPO hyperparameters (``hyperparams/trpo.yml``, its
               MuJoCo ``-v4`` entries, applied to ``-v5``), with ``VecNormalize`` where the zoo says
               ``normalize: true`` (gamma = the algorithm's, as the zoo does). Tasks the zoo does
               not list (Reacher, Pusher, InvertedPendulum) fall back to sb3's defaults there,
               so they are not run on this side.

Same seeds, same frames, same evaluation for every side:

* Budgets are exact: N must be a multiple of every side's batch (ours: ``frames_per_batch``
  1024; sb3: ``n_steps * n_envs`` = 2048 for both sb3 sides), else the script refuses to run,
  because sb3's ``learn`` rounds up to whole rollouts. ``100k`` = 100352 = 49 * 2048 = 98 * 1024;
  ``1M`` = 1001472 = 489 * 2048. The frames actually trained (``summary.json``'s ``frames``,
  ``model.num_timesteps``) are recorded.
* Evaluation of the final policy: 10 episodes, deterministic (mean action), on a fresh
  single env seeded once with ``seed + 1_000_003`` (our loop's ``EVAL_SEED_OFFSET``; then
  unseeded resets), raw extrinsic return. Observation normalisation at evaluation uses the
  frozen training statistics on both sides (ours: ``make_eval_env`` loads the training
  ``RunningObservationNorm``; sb3_zoo: the training ``VecNormalize``'s ``obs_rms``, clip 10,
  not updated). sb3's ``predict`` clips actions to the bounds, as ours does.
* sb3 runs in this process with ``torch.set_num_threads(1)`` (ours: ``torch_threads: 1``).
* The sb3 sides take any task our side takes, through the gymnasium copy our collection batches
  (:func:`curiosity_rl.envs.base_env.gymnasium_copy`): a gymnasium id, or a dm-control
  ``domain-task`` (``cartpole-swingup_sparse``, the flat observation of
  :class:`~curiosity_rl.envs.dm_control.DMControlGymnasium`). ``--sb3-action-repeat K`` holds each
  sb3 action for K simulator steps (:class:`~curiosity_rl.envs.action_repeat.ActionRepeat`, ours'
  ``env.action_repeat``); ``--frames`` still counts simulator steps, so sb3 learns ``frames / K``
  policy steps and the budget must be a multiple of ``K * n_steps * n_envs``.

One JSON per run, ``benchmarks/results/peers/<tag>/<side>_<task>_s<seed>.json``, written as
each run finishes; a run whose JSON exists is skipped, so ``nohup`` + restart is safe (an
interrupted run of ours is restarted from scratch, not resumed, so its seeding stays that of
a fresh run). Seeds are the outer loop, so a partial benchmark has every task side by side.
The table (median over seeds of each run's mean return, per task and side; ratio ours/sb3)
is printed and written to ``benchmarks/results/peers/<tag>/table.md``.

Needs ``pip install -e .[peers]`` (sb3-contrib; never a runtime dependency).
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from benchmarks.common import RESULTS as _RESULTS  # noqa: E402
from benchmarks.common import ROOT, cpu_model, git_commit  # noqa: E402
from curiosity_rl.training.atomic import atomic_write_text  # noqa: E402
from curiosity_rl.training.evaluation import EVAL_SEED_OFFSET  # noqa: E402  (our loop's rule, for both sides)

# the generic defaults themselves, not a task file (a task file may carry its own settings, as
# trpo_ant.yaml does); the early ours-side runs named configs/trpo_hopper.yaml, then equal to base.yaml
# (tests/test_trpo_ablation.py checks their recorded settings are base.yaml's)
CONFIG = ROOT / "configs" / "base.yaml"
RESULTS = _RESULTS / "peers"
RUNS = ROOT / "runs" / "peers"

TASKS = ["Ant-v5", "HalfCheetah-v5", "Hopper-v5", "Walker2d-v5", "Humanoid-v5",
         "Reacher-v5", "Pusher-v5", "InvertedPendulum-v5"]
SIDES = ["ours", "sb3", "sb3_zoo"]
BUDGETS = {"100k": 100_352, "1M": 1_001_472}  # multiples of 1024 and of 2048
EVAL_EPISODES = 10
OURS_FRAMES_PER_BATCH = 1024  # configs/base.yaml collector.frames_per_batch

# rl-baselines3-zoo hyperparams/trpo.yml: the MuJoCo entries (Ant/HalfCheetah/Hopper/Walker2d/
# Humanoid -v4) all inherit its pybullet defaults; HalfCheetah adds target_kl 0.04. The zoo's
# n_timesteps is replaced by our budget. Values are facts from the zoo's file, not its code.
_ZOO_MUJOCO = {
    "normalize": True, "n_envs": 2, "policy": "MlpPolicy", "batch_size": 128, "n_steps": 1024,
    "gamma": 0.99, "gae_lambda": 0.95, "sub_sampling_factor": 1, "cg_max_steps": 25,
    "cg_damping": 0.1, "n_critic_updates": 20, "learning_rate": 1e-3,
}
ZOO = {
    "Ant-v5": dict(_ZOO_MUJOCO),
    "HalfCheetah-v5": {**_ZOO_MUJOCO, "target_kl": 0.04},
    "Hopper-v5": dict(_ZOO_MUJOCO),
    "Walker2d-v5": dict(_ZOO_MUJOCO),
    "Humanoid-v5": dict(_ZOO_MUJOCO),
}
SB3_DEFAULT = {"normalize": False, "n_envs": 1, "policy": "MlpPolicy"}  # everything else: TRPO's defaults


# --------------------------------------------------------------------------- helpers
def machine() -> dict:
    info = {"nproc": os.cpu_count(), "cpu": cpu_model(), "commit": git_commit(), "platform": platform.platform(),
            "python": platform.python_version()}
    for mod in ("torch", "torchrl", "gymnasium", "mujoco", "stable_baselines3", "sb3_contrib"):
        try:
            info[mod] = __import__(mod).__version__
        except ImportError:
            info[mod] = None
    try:
        info["loadavg_at_start"] = os.getloadavg()
    except OSError:
        pass
    return info


def result_path(results: Path, side: str, task: str, seed: int) -> Path:
    return results / f"{side}_{task}_s{seed}.json"


def write_json(path: Path, record: dict) -> None:
    atomic_write_text(path, json.dumps(record, indent=2) + "\n")


def parse_sets(items: list[str]) -> dict:
    import yaml

    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"error: --sb3-set needs key=value, got {item!r}")
        out[key] = yaml.safe_load(value)
    return out


def sb3_hyperparameters(side: str, task: str, overrides: dict | None = None) -> dict | None:
    """The hyperparameters of an sb3 side for ``task`` (None: the side does not run it)."""
    if side == "sb3":
        hp = dict(SB3_DEFAULT)
    elif side == "sb3_zoo":
        if task not in ZOO:
            return None
        hp = dict(ZOO[task])
    else:
        raise ValueError(side)
    hp.update(overrides or {})
    return hp


def sb3_batch(hp: dict, action_repeat: int = 1) -> int:
    """Simulator frames per sb3 rollout: ``n_steps * n_envs * action_repeat`` (TRPO's default n_steps is 2048)."""
    return int(hp.get("n_steps", 2048)) * int(hp.get("n_envs", 1)) * int(action_repeat)


def sb3_env_factory(task: str, env_kwargs: dict | None = None, action_repeat: int = 1):
    """A callable making one gymnasium copy of ``task`` as our side's collection does: a registered
    gymnasium id (``Sparse<Task>-v5`` included) through ``gymnasium.make(task, **env_kwargs)``, any
    other name as a dm-control ``domain-task``; each wrapped in ``ActionRepeat(action_repeat)``."""
    import gymnasium

    import curiosity_rl.envs  # noqa: F401  (registers the Sparse<Task>-v5 ids)
    from curiosity_rl.envs.base_env import gymnasium_copy

    backend = "gym" if task in gymnasium.registry else "dmc"
    if backend == "dmc" and env_kwargs:
        raise SystemExit(f"error: --sb3-env-set {sorted(env_kwargs)}: options for gymnasium ids only, "
                         f"not the dm-control task {task!r}")
    return gymnasium_copy(backend, task, None, int(action_repeat), dict(env_kwargs or {}) or None)


def ours_batch(overrides: list[str]) -> int:
    for item in overrides:
        if item.startswith("collector.frames_per_batch="):
            return int(item.split("=", 1)[1])
    return OURS_FRAMES_PER_BATCH


# --------------------------------------------------------------------------- our side
def run_ours(task: str, seed: int, frames: int, run_dir: Path, overrides: list[str] | None = None) -> dict:
    """Train our TRPO through scripts/train.py in a subprocess and return the run record."""
    overrides = list(overrides or [])
    if run_dir.exists():  # an interrupted run: start again (a resumed run reseeds its env differently)
        shutil.rmtree(run_dir)
    run_dir.parent.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, str(ROOT / "scripts" / "train.py"), "--config", str(CONFIG),
           f"env.name={task}", f"seed={seed}", f"collector.total_frames={frames}",
           f"output_dir={run_dir}", "logger.progress_bar=false", f"eval.episodes={EVAL_EPISODES}",
           f"eval.every_frames={frames}", *overrides]
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    env["PYTHONPATH"] = str(ROOT) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
    total = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"train.py failed ({proc.returncode}) for {task} s{seed}:\n{proc.stderr[-3000:]}")
    summary = json.loads((run_dir / "summary.json").read_text())
    import yaml

    config = yaml.safe_load((run_dir / "config.yaml").read_text())
    return {
        "side": "ours", "task": task, "seed": int(summary["seed"]), "frames_requested": frames,
        "frames": int(summary["frames"]), "batch_frames": ours_batch(overrides),
        "command": " ".join(cmd[1:]).replace(str(ROOT) + "/", ""),
        "hyperparameters": config,
        "eval_episodes": len(summary["final_eval_returns"]), "eval_seed": seed + EVAL_SEED_OFFSET,
        "eval_returns": summary["final_eval_returns"], "eval_lengths": summary["final_eval_lengths"],
        "eval_return_mean": summary["final_eval_return_mean"],
        "train_wall_time_s": summary["wall_time_s"], "total_wall_time_s": round(total, 3),
        "fps": summary["fps"],
    }


# --------------------------------------------------------------------------- sb3 sides
def _evaluate_sb3(model, task: str, seed: int, obs_rms_normalize=None, episodes: int = EVAL_EPISODES,
                  env_kwargs: dict | None = None, action_repeat: int = 1) -> dict:
    """Deterministic episodes on a fresh env (:func:`sb3_env_factory`'s) seeded once with
    ``seed + EVAL_SEED_OFFSET``; lengths count policy steps."""
    env = sb3_env_factory(task, env_kwargs, action_repeat)()
    returns, lengths = [], []
    obs, _ = env.reset(seed=seed + EVAL_SEED_OFFSET)
    for _ in range(episodes):
        total, steps, done = 0.0, 0, False
        while not done:
            x = obs if obs_rms_normalize is None else obs_rms_normalize(obs)
            action, _ = model.predict(x, deterministic=True)
            obs, reward, terminated, truncated, _ = env.step(action)
            total += float(reward)
            steps += 1
            done = terminated or truncated
        returns.append(total)
        lengths.append(steps)
        obs, _ = env.reset()
    env.close()
    return {"returns": returns, "lengths": lengths}


def run_sb3(side: str, task: str, seed: int, frames: int, overrides: dict | None = None,
            log_dir: Path | None = None, env_kwargs: dict | None = None, action_repeat: int = 1) -> dict:
    """Train sb3-contrib TRPO (defaults or the zoo's) for exactly ``frames`` simulator steps and evaluate it.

    ``env_kwargs`` go to ``gymnasium.make`` for training and evaluation, e.g. a ``Sparse<Task>-v5``'s
    ``threshold`` and ``max_episode_steps`` (ours takes the same as ``env.sparse_threshold`` and
    ``env.max_episode_steps``). ``action_repeat``: each action held for that many simulator steps
    (``frames / action_repeat`` policy steps are learned).

    ``log_dir``: where sb3's logger writes its per-iteration ``progress.csv`` (none by default);
    ``benchmarks/trpo_dynamics.py`` reads it."""
    import gymnasium
    import torch
    from sb3_contrib import TRPO
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    import curiosity_rl.envs  # noqa: F401  (registers the Sparse<Task>-v5 ids)

    hp = sb3_hyperparameters(side, task, overrides)
    if hp is None:
        raise ValueError(f"{side} has no hyperparameters for {task}")
    torch.set_num_threads(1)
    kwargs = {k: v for k, v in hp.items() if k not in ("normalize", "n_envs", "policy")}
    t0 = time.perf_counter()
    repeat = int(action_repeat)
    if repeat == 1 and task in gymnasium.registry:
        venv = make_vec_env(task, n_envs=int(hp["n_envs"]), seed=seed, env_kwargs=dict(env_kwargs or {}))
    else:
        venv = make_vec_env(sb3_env_factory(task, env_kwargs, repeat), n_envs=int(hp["n_envs"]), seed=seed)
    if hp["normalize"]:
        venv = VecNormalize(venv, gamma=hp.get("gamma", 0.99))  # the zoo: normalize_kwargs gamma = algo's
    model = TRPO(hp["policy"], venv, seed=seed, verbose=0, device="cpu", **kwargs)
    if log_dir is not None:
        from stable_baselines3.common.logger import configure

        model.set_logger(configure(str(log_dir), ["csv"]))
    t1 = time.perf_counter()
    if frames % repeat:
        raise ValueError(f"frames {frames} is not a multiple of the action repeat {repeat}")
    model.learn(total_timesteps=frames // repeat)
    train_time = time.perf_counter() - t1
    normalize = None
    if hp["normalize"]:
        venv.training = False  # frozen statistics from here on
        normalize = venv.normalize_obs
    ev = _evaluate_sb3(model, task, seed, normalize, env_kwargs=env_kwargs, action_repeat=repeat)
    total = time.perf_counter() - t0
    # the values the model actually used (defaults included)
    used = {k: getattr(model, k) for k in ("n_steps", "batch_size", "gamma", "gae_lambda", "cg_max_steps",
                                           "cg_damping", "line_search_shrinking_factor", "line_search_max_iter",
                                           "n_critic_updates", "target_kl", "sub_sampling_factor",
                                           "normalize_advantage", "use_sde") if hasattr(model, k)}
    used["learning_rate"] = model.learning_rate if not callable(model.learning_rate) else "schedule"
    used["n_envs"] = model.n_envs
    used["net_arch"] = str(model.policy.net_arch)
    used["activation_fn"] = model.policy.activation_fn.__name__
    venv.close()
    return {
        "side": side, "task": task, "seed": seed, "frames_requested": frames,
        "frames": int(model.num_timesteps) * repeat, "batch_frames": sb3_batch(hp, repeat),
        "action_repeat": repeat, "policy_steps": int(model.num_timesteps),
        "hyperparameters": {"given": hp, "used": used}, "env_kwargs": dict(env_kwargs or {}),
        "eval_episodes": len(ev["returns"]), "eval_seed": seed + EVAL_SEED_OFFSET,
        "eval_returns": ev["returns"], "eval_lengths": ev["lengths"],
        "eval_return_mean": sum(ev["returns"]) / len(ev["returns"]),
        "train_wall_time_s": round(train_time, 3), "total_wall_time_s": round(total, 3),
        "fps": round(model.num_timesteps * repeat / train_time, 1),
    }


# --------------------------------------------------------------------------- driver
def check_budget(frames: int, sides: list[str], tasks: list[str], sb3_set: dict, ours_set: list[str],
                 sb3_action_repeat: int = 1) -> None:
    batches = {}
    if "ours" in sides:
        batches["ours"] = ours_batch(ours_set)
    for side in ("sb3", "sb3_zoo"):
        if side in sides:
            for task in tasks:
                hp = sb3_hyperparameters(side, task, sb3_set)
                if hp is not None:
                    batches[f"{side} {task}"] = sb3_batch(hp, sb3_action_repeat)
    lcm = 1
    for b in batches.values():
        lcm = lcm * b // math.gcd(lcm, b)
    if frames % lcm:
        raise SystemExit(f"error: --frames {frames} is not a multiple of every side's batch {batches} "
                         f"(lcm {lcm}); sb3's learn() would overshoot, so the budgets would differ. "
                         f"Use e.g. {math.ceil(frames / lcm) * lcm}.")


def run_all(tag: str, frames: int, seeds: list[int], tasks: list[str], sides: list[str],
            sb3_set: dict | None = None, ours_set: list[str] | None = None,
            results: Path | None = None, runs: Path | None = None, log=print,
            sb3_env: dict | None = None, sb3_action_repeat: int = 1) -> list[Path]:
    """Run every missing (seed, task, side), seeds outermost; return the JSON paths written."""
    sb3_set, ours_set = dict(sb3_set or {}), list(ours_set or [])
    results = results or RESULTS / tag
    runs = runs or RUNS / tag
    check_budget(frames, sides, tasks, sb3_set, ours_set, sb3_action_repeat)
    info = machine()
    written = []
    for seed in seeds:
        for task in tasks:
            for side in sides:
                path = result_path(results, side, task, seed)
                if path.exists():
                    continue
                if side != "ours" and sb3_hyperparameters(side, task, sb3_set) is None:
                    continue  # the zoo has no entry for this task
                log(f"[{_dt.datetime.now():%H:%M:%S}] {side} {task} seed {seed} ({frames} frames) ...")
                if side == "ours":
                    record = run_ours(task, seed, frames, runs / f"ours_{task}_s{seed}", ours_set)
                else:
                    record = run_sb3(side, task, seed, frames, sb3_set, env_kwargs=sb3_env,
                                     action_repeat=sb3_action_repeat)
                record.update(tag=tag, date=_dt.datetime.now().isoformat(timespec="seconds"),
                              machine=info, overrides={"sb3": sb3_set, "ours": ours_set, "sb3_env": dict(sb3_env or {}),
                                                       "sb3_action_repeat": sb3_action_repeat})
                write_json(path, record)
                written.append(path)
                log(f"    -> {record['eval_return_mean']:.1f} (frames {record['frames']}, "
                    f"{record['train_wall_time_s']:.0f} s training)")
    return written


def load_results(results: Path) -> list[dict]:
    return [json.loads(p.read_text()) for p in sorted(results.glob("*_s*.json"))]


def with_sides_from(records: list[dict], others: list[dict]) -> list[dict]:
    """``records`` plus the runs of ``others`` whose side ``records`` lacks (an ours-only ablation
    tag against another tag's sb3 runs). The borrowed runs must match on frames, task and seed
    set: a table that compares unequal budgets or seeds is refused (ValueError)."""
    have = {r["side"] for r in records}
    borrowed = [r for r in others if r["side"] not in have]
    for task in {r["task"] for r in records}:
        mine = [r for r in records if r["task"] == task]
        theirs = [r for r in borrowed if r["task"] == task]
        if theirs and ({r["frames"] for r in theirs} != {r["frames"] for r in mine}
                       or not {r["seed"] for r in mine} <= {r["seed"] for r in theirs}):
            raise ValueError(f"{task}: the borrowed runs have frames {sorted({r['frames'] for r in theirs})}, seeds "
                             f"{sorted({r['seed'] for r in theirs})}; ours {sorted({r['frames'] for r in mine})}, "
                             f"seeds {sorted({r['seed'] for r in mine})}")
    seeds = {(r["task"], r["seed"]) for r in records}
    return records + [r for r in borrowed if (r["task"], r["seed"]) in seeds]


def _fmt(x: float | None) -> str:
    return "—" if x is None else f"{x:.1f}"


def _ratio(ours: float | None, other: float | None) -> str:
    """ours/other for positive returns; for negative returns (Reacher, Pusher) other/ours,
    marked †, so that > 1 still means ours is better."""
    if ours is None or other is None:
        return "—"
    if ours > 0 and other > 0:
        return f"{ours / other:.2f}"
    if ours < 0 and other < 0:
        return f"{other / ours:.2f}†"
    return "ours better" if ours > other else "ours worse"


def table(records: list[dict]) -> str:
    by = {}
    for r in records:
        by.setdefault((r["task"], r["side"]), []).append(r)
    sides = [s for s in SIDES if any(k[1] == s for k in by)]
    tasks = [t for t in TASKS if any(k[0] == t for k in by)] + sorted(
        {k[0] for k in by} - set(TASKS))
    head = ["task"]
    for s in sides:
        head.append(f"{s} median (seeds)")
    if "ours" in sides and "sb3" in sides:
        head += ["ratio ours/sb3", "ours >= sb3"]
    if "ours" in sides and "sb3_zoo" in sides:
        head.append("ratio ours/sb3_zoo")
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    frames_seen = set()
    for t in tasks:
        med = {}
        row = [t]
        for s in sides:
            rs = by.get((t, s), [])
            frames_seen.update(r["frames"] for r in rs)
            if rs:
                med[s] = statistics.median(r["eval_return_mean"] for r in rs)
                seeds = ",".join(str(r["seed"]) for r in sorted(rs, key=lambda r: r["seed"]))
                row.append(f"{_fmt(med[s])} ({seeds})")
            else:
                med[s] = None
                row.append("—")
        if "ours" in sides and "sb3" in sides:
            row.append(_ratio(med["ours"], med["sb3"]))
            row.append("—" if None in (med["ours"], med["sb3"]) else ("yes" if med["ours"] >= med["sb3"] else "**no**"))
        if "ours" in sides and "sb3_zoo" in sides:
            row.append(_ratio(med["ours"], med["sb3_zoo"]))
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    lines.append(f"Median over seeds of each run's mean final deterministic return ({EVAL_EPISODES} episodes); "
                 f"frames trained per run: {', '.join(str(f) for f in sorted(frames_seen))}. "
                 "† negative returns: the ratio is sb3/ours, so > 1 still means ours is better.")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    p.add_argument("--budget", choices=sorted(BUDGETS), help="a named exact budget (tag = budget)")
    p.add_argument("--frames", type=int, help="a custom budget (needs --tag)")
    p.add_argument("--tag", help="results go to benchmarks/results/peers/<tag>/")
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--tasks", nargs="+", default=TASKS)
    p.add_argument("--sides", nargs="+", choices=SIDES, default=["ours", "sb3"])
    p.add_argument("--sb3-set", nargs="*", default=[], metavar="KEY=VALUE",
                   help="override sb3 hyperparameters on both sb3 sides (e.g. n_steps=512)")
    p.add_argument("--sb3-env-set", nargs="*", default=[], metavar="KEY=VALUE",
                   help="gymnasium.make options of the sb3 sides' task (e.g. threshold=20 max_episode_steps=100 "
                        "for a Sparse<Task>-v5; give ours the same through --ours-set env.*)")
    p.add_argument("--sb3-action-repeat", type=int, default=1, metavar="K",
                   help="the sb3 sides hold each action for K simulator steps (ours: --ours-set env.action_repeat=K)")
    p.add_argument("--ours-set", nargs="*", default=[], metavar="KEY=VALUE",
                   help="extra scripts/train.py overrides for our side")
    p.add_argument("--results-dir", type=Path, help="default benchmarks/results/peers/<tag>")
    p.add_argument("--runs-dir", type=Path, help="our run directories; default runs/peers/<tag>")
    p.add_argument("--table", action="store_true", help="only print and write the table")
    p.add_argument("--against", help="also tabulate this tag's runs of the sides this tag lacks (same tasks, "
                                     "frames and seeds), e.g. an ours-only ablation against tag 100k's sb3")
    args = p.parse_args(argv)

    tag = args.tag or args.budget
    if tag is None:
        p.error("give --budget or --tag (with --frames)")
    frames = args.frames if args.frames is not None else BUDGETS.get(args.budget or tag)
    results = args.results_dir or RESULTS / tag
    if args.sb3_action_repeat < 1:
        p.error(f"--sb3-action-repeat must be >= 1, got {args.sb3_action_repeat}")
    if not args.table:
        if frames is None:
            p.error("--frames is needed for a custom --tag")
        run_all(tag, frames, args.seeds, args.tasks, args.sides, parse_sets(args.sb3_set), args.ours_set,
                results, args.runs_dir, log=lambda s: print(s, flush=True), sb3_env=parse_sets(args.sb3_env_set),
                sb3_action_repeat=args.sb3_action_repeat)
    records = load_results(results)
    if args.against:
        try:
            records = with_sides_from(records, load_results(RESULTS / args.against))
        except ValueError as err:
            p.error(f"--against {args.against}: {err}")
    text = table(records)
    if args.against:
        text += f"\nSides other than this tag's from tag {args.against} (benchmarks/results/peers/{args.against}/).\n"
    print(text)
    results.mkdir(parents=True, exist_ok=True)
    (results / "table.md").write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
