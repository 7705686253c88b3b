#!/usr/bin/env bash
# Issue 8's sparse-reward benchmark: TRPO, TRPO-EXP (RND) and Dual TRPO (RND) on
# cartpole-swingup_sparse and MountainCarContinuous-v0, 500k frames, seeds 0-3, configs in
# configs/sparse/. Safe to rerun (finished runs are skipped, interrupted ones resume).
# Per-run JSON: benchmarks/results/learning/sparse_500k/; run dirs: runs/bench/sparse_500k/.
# Table and plots: python scripts/report.py runs/bench/sparse_500k --out benchmarks/results/report_sparse \
#   --success cartpole-swingup_sparse=600 MountainCarContinuous-v0=90
set -u
cd "$(dirname "$0")/.."
. .venv/bin/activate
export MUJOCO_GL=egl
CONFIGS="sparse/trpo_cartpole sparse/trpo_rnd_cartpole sparse/dual_cartpole
sparse/trpo_mountaincar sparse/trpo_rnd_mountaincar sparse/dual_mountaincar"
python benchmarks/learning.py --tag sparse_500k --frames 500000 --seeds ${SEEDS:-0 1 2 3} --configs $CONFIGS
# cartpole-swingup_sparse again with action repeat 4, 4096-frame batches and max_kl 0.02
# (configs/sparse/*_cartpole_ar4.yaml): the levers of the seed-0 probes in BENCHMARKS.md section 3
python benchmarks/learning.py --tag sparse_ar4_500k --frames 500000 --seeds ${SEEDS:-0 1 2 3} \
  --configs sparse/trpo_cartpole_ar4 sparse/trpo_rnd_cartpole_ar4 sparse/dual_cartpole_ar4
# the same three at 2M frames, where Dual TRPO's seed-0 probe climbed to 479 and TRPO's to 85
python benchmarks/learning.py --tag sparse_ar4_2M --frames 2000000 --seeds ${SEEDS:-0 1 2 3} \
  --configs sparse/dual_cartpole_ar4 sparse/trpo_cartpole_ar4 sparse/trpo_rnd_cartpole_ar4
