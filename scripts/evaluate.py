#!/usr/bin/env python
"""Evaluate a run's checkpoint: deterministic (target) policy, extrinsic reward, mean ± std;
optionally record one episode as MP4 with MuJoCo's off-screen renderer.

    python scripts/evaluate.py runs/dual_trpo_Walker2d-v5_s0 --episodes 10
    MUJOCO_GL=egl python scripts/evaluate.py RUN_DIR --episodes 5 --video walker.mp4

See curiosity_rl/experiments/evaluate.py.
"""
from __future__ import annotations

import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")

if __name__ == "__main__":
    from curiosity_rl.experiments.evaluate import main

    sys.exit(main())
