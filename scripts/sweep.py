#!/usr/bin/env python
"""Run the cross product of a grid of config overrides and seeds on Ray (local or a cluster).

    python scripts/sweep.py --config configs/dual_walker.yaml --seeds 5 \
        --grid algorithm=trpo,trpo_exp,dual_trpo env.name=Hopper-v5,Walker2d-v5 --out runs/sweep1
    python scripts/sweep.py ... --set collector.total_frames=200000 eval.episodes=10
    python scripts/sweep.py ... --address auto        # join a running Ray cluster

Rerun the same command to resume: finished trials are skipped, checkpointed ones resumed.
Exit code 0 = every trial succeeded, 1 = some failed (listed with their logs), 2 = bad input.
See curiosity_rl/experiments/sweep.py.
"""
from __future__ import annotations

import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")

if __name__ == "__main__":
    from curiosity_rl.experiments.sweep import main

    sys.exit(main())
