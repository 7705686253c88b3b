#!/usr/bin/env python
"""Train a curiosity_rl agent from a YAML config.

    python scripts/train.py --config configs/dual_walker.yaml [key.sub=value ...]
    python scripts/train.py --resume runs/dual_trpo_Walker2d-v5_s0
    python scripts/train.py --help        # every config key with its default

Invalid input (unknown key, wrong type, impossible value, unknown task, missing file,
unusable checkpoint) is one line on stderr and exit code 2, before anything is written.
Non-finite data with ``train.nonfinite=raise`` is one line on stderr and exit code 1; the
last checkpoint is intact (``--resume RUN_DIR train.nonfinite=skip`` continues from it).
"""
from __future__ import annotations

import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")


def main(argv: list[str] | None = None) -> int:
    from curiosity_rl.training.checkpoint import CheckpointError
    from curiosity_rl.training.config import ConfigError, parse_args

    try:
        cfg, resume_dir = parse_args(argv, prog="train.py")
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    from curiosity_rl.extras import missing

    needs = []  # optional packages the config asks for (pyproject.toml extras)
    if cfg.logger.video_every_frames is not None:
        needs.append(("logger.video_every_frames", ("imageio", "imageio_ffmpeg"), "experiments"))
    if cfg.logger.backend == "tensorboard":
        needs.append(("logger.backend=tensorboard", ("tensorboard",), "experiments"))
    if cfg.logger.backend == "wandb":
        needs.append(("logger.backend=wandb", ("wandb",), "wandb"))
    for what, modules, extra in needs:
        if (problem := missing(what, *modules, extra=extra)) is not None:
            print(f"error: {problem}", file=sys.stderr)
            return 2

    from curiosity_rl.training.loop import RunExistsError, train
    from curiosity_rl.algorithms.nonfinite import NonFiniteError

    try:
        result = train(cfg, resume=resume_dir is not None)
    except (CheckpointError, RunExistsError, ConfigError) as exc:  # ConfigError: a key only the env can check
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except NonFiniteError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    s = result.summary
    print(
        f"{s['algorithm']} on {s['env']} (seed {s['seed']}): {s['frames']} frames in {s['wall_time_s']:.0f} s "
        f"({s['fps']} frames/s); final deterministic return {s['final_eval_return_mean']:.1f} "
        f"± {s['final_eval_return_std']:.1f} over {s['final_eval_episodes']} episodes -> {result.run_dir}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
