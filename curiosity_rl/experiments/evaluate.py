"""Evaluate a run's checkpoint: the deterministic (target) policy on extrinsic reward, and video.

    python scripts/evaluate.py runs/dual_trpo_Walker2d-v5_s0 --episodes 10
    MUJOCO_GL=egl python scripts/evaluate.py RUN_DIR --episodes 5 --video walker.mp4

The policy is ``checkpoints/last.pt``'s ``"policy"`` (for Dual TRPO the target policy, the one
the training loop evaluates), rebuilt from the checkpoint's own config; observations are
normalised with the checkpoint's frozen statistics. Evaluation follows
:func:`curiosity_rl.training.evaluation.evaluate` (mean action, return = sum of the env's
reward). ``--video`` renders one more episode, on an env with the same seed as the first
evaluation episode (so the same episode, and the same return), with MuJoCo's off-screen
renderer: ``reset frame + one frame per step`` at the task's real-time frame rate.
"""
from __future__ import annotations

import argparse
import os
import sys
from dataclasses import dataclass
from pathlib import Path

__all__ = ["LoadedRun", "load_run", "rollout_raw", "unnormalized", "evaluate_run", "main"]


@dataclass
class LoadedRun:
    cfg: object  # curiosity_rl.training.config.Config
    policy: object  # torch.nn.Module
    obs_norm: dict | None
    frames: int
    checkpoint_path: Path


def load_run(run_dir: str | os.PathLike) -> LoadedRun:
    """Rebuild the evaluated policy of a run from ``RUN_DIR/checkpoints/last.pt``.

    Raises:
        CheckpointError: missing, unreadable or foreign checkpoint
            (:func:`~curiosity_rl.training.checkpoint.load_checkpoint`), or one whose
            config no longer loads.
    """
    from curiosity_rl.envs import make_eval_env
    from curiosity_rl.algorithms import build_agent
    from curiosity_rl.training.checkpoint import CheckpointError, load_checkpoint
    from curiosity_rl.training.config import config_from_dict
    from curiosity_rl.training.loop import CHECKPOINT

    path = Path(run_dir) / CHECKPOINT
    payload = load_checkpoint(path)
    try:
        cfg = config_from_dict(payload["config"])
    except Exception as exc:  # noqa: BLE001 - a config this version no longer accepts
        raise CheckpointError(f"checkpoint {path} has an unusable config ({type(exc).__name__}: {exc})") from None
    env = make_eval_env(cfg.env, seed=0, obs_norm_state_dict=payload.get("obs_norm"))
    try:
        agent = build_agent(cfg, env)
        agent.policy.load_state_dict(payload["policy"])
    except (KeyError, RuntimeError) as exc:
        raise CheckpointError(f"checkpoint {path} does not fit its own config: {exc}") from None
    finally:
        env.close()
    agent.policy.eval()
    return LoadedRun(cfg, agent.policy, payload.get("obs_norm"), int(payload.get("frames", 0)), path)


def unnormalized(obs, obs_norm: dict | None):
    """``obs`` in the simulator's own units: a run's frozen running normalisation
    (``obs_norm``, the state dict :func:`load_run` gives; None: none) undone."""
    if obs_norm is None:
        return obs
    return obs * obs_norm["stats.var"].clamp_min(1e-8).sqrt() + obs_norm["stats.mean"]


def rollout_raw(run: LoadedRun, exploration_type=None, max_steps: int = 1000, seed: int | None = None):
    """One episode of ``run``'s policy on its evaluation env (deterministic unless
    ``exploration_type`` says otherwise), with the observations un-normalised. ``seed``
    (default: the run's evaluation seed) seeds the env and torch's sampling.

    Returns ``(rollout, raw_observations)``: the TorchRL rollout (normalised
    ``"observation"``, extrinsic ``("next", "reward")``) and ``[T, obs_dim]`` observations in
    the simulator's own units, for analyses of what the policy does (a gait's posture, where a
    pole is).
    """
    import torch
    from torchrl.envs.utils import ExplorationType, set_exploration_type

    from curiosity_rl.envs import make_eval_env

    from curiosity_rl.training.evaluation import EVAL_SEED_OFFSET

    seed = run.cfg.seed + EVAL_SEED_OFFSET if seed is None else seed
    env = make_eval_env(run.cfg.env, seed=seed, obs_norm_state_dict=run.obs_norm)
    torch.manual_seed(seed)  # sampled actions repeat from run to run too
    try:
        with set_exploration_type(exploration_type or ExplorationType.DETERMINISTIC), torch.no_grad():
            td = env.rollout(max_steps, run.policy)
    finally:
        env.close()
    return td, unnormalized(td["observation"], run.obs_norm)


def evaluate_run(run_dir: str | os.PathLike, episodes: int = 10, seed: int | None = None,
                 video: str | os.PathLike | None = None, video_width: int = 320, video_height: int = 240,
                 video_max_steps: int = 100_000) -> dict:
    """Evaluate ``episodes`` episodes (and record one to ``video``); returns
    ``{"mean", "std", "returns", "lengths", "seed", "frames", "algorithm", "env", "video": {...} | None}``."""
    from curiosity_rl.envs import make_eval_env
    from curiosity_rl.training.evaluation import EVAL_SEED_OFFSET, evaluate
    from curiosity_rl.training.loggers import record_episode, write_mp4

    run = load_run(run_dir)
    seed = run.cfg.seed + EVAL_SEED_OFFSET if seed is None else seed
    env = make_eval_env(run.cfg.env, seed=seed, obs_norm_state_dict=run.obs_norm)
    try:
        result = evaluate(run.policy, env, episodes)
    finally:
        env.close()
    result.update(seed=seed, frames=run.frames, algorithm=run.cfg.algorithm, env=run.cfg.env.name, video=None)
    if video is not None:
        env = make_eval_env(run.cfg.env, seed=seed, obs_norm_state_dict=run.obs_norm)
        try:
            ep = record_episode(run.policy, env, max_steps=video_max_steps, width=video_width, height=video_height)
        finally:
            env.close()
        path = write_mp4(video, ep.frames, ep.fps)
        result["video"] = {"path": str(path), "frames": int(len(ep.frames)), "steps": ep.length,
                           "return": ep.episode_return, "fps": ep.fps}
    return result


def main(argv: list[str] | None = None) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")
    p = argparse.ArgumentParser(prog="evaluate.py", description="Evaluate a run's checkpoint (deterministic "
                                "policy, extrinsic reward), optionally recording an MP4.")
    p.add_argument("run_dir", help="run directory holding checkpoints/last.pt")
    p.add_argument("--episodes", type=int, default=10, help="evaluation episodes (default 10)")
    p.add_argument("--seed", type=int, default=None,
                   help="seed of the evaluation env (default: the run's seed + 1000003, as in training)")
    p.add_argument("--video", metavar="OUT.mp4", default=None, help="record one episode to this MP4")
    p.add_argument("--width", type=int, default=320, help="video width in pixels (default 320)")
    p.add_argument("--height", type=int, default=240, help="video height in pixels (default 240)")
    p.add_argument("--video-max-steps", type=int, default=100_000, help="cut the video after this many steps")
    args = p.parse_args(argv)
    if args.episodes < 1:
        print("error: --episodes must be >= 1", file=sys.stderr)
        return 2
    from curiosity_rl.extras import missing

    if args.video and (problem := missing("evaluate.py --video", "imageio", "imageio_ffmpeg")) is not None:
        print(f"error: {problem}", file=sys.stderr)
        return 2
    from curiosity_rl.training.checkpoint import CheckpointError

    try:
        r = evaluate_run(args.run_dir, args.episodes, args.seed, args.video, args.width, args.height,
                         args.video_max_steps)
    except CheckpointError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{r['algorithm']} on {r['env']} ({r['frames']:,} frames trained): deterministic return "
          f"{r['mean']:.1f} ± {r['std']:.1f} over {len(r['returns'])} episodes (env seed {r['seed']}; "
          f"mean length {sum(r['lengths']) / len(r['lengths']):.0f} steps)")
    if r["video"]:
        v = r["video"]
        print(f"video: {v['path']}: {v['frames']} frames (reset + {v['steps']} steps) at {v['fps']:.0f} fps, "
              f"episode return {v['return']:.1f}")
    return 0
