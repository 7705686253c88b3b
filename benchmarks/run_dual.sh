#!/usr/bin/env bash
# Issue 16's campaign ("Dual TRPO that pays"), in priority order; safe to rerun (finished runs
# are skipped, interrupted ones resume; two copies may share the queue, see learning.py).
# Start with: nohup bash benchmarks/run_dual.sh &   Table: python benchmarks/dual_screen.py
# Per-run JSON: benchmarks/results/learning/<tag>/; run dirs: runs/bench/<tag>/.
set -u
cd "$(dirname "$0")/.."
. .venv/bin/activate
export MUJOCO_GL=egl
# 1. Screening on Hopper-v5, 1M frames, seeds 0-2: every mechanism alone (configs/screen/),
#    against TRPO and the report's Dual TRPO (benchmarks/results/learning/1M/, same seeds).
#    Actor-only sync ran as `--set dual.sync_critic=false` under its own tag.
python benchmarks/learning.py --tag 1M_dual_actorsync --seeds 0 1 2 --configs dual_hopper --set dual.sync_critic=false
python benchmarks/learning.py --tag 1M_screen --seeds 0 1 2 --configs screen/dual_hopper_traced \
  screen/dual_hopper_klpen screen/dual_hopper_mixed screen/dual_hopper_combo
#    Ruled out on the dense tasks by seed 0 and their diagnostics (BENCHMARKS.md section 5), kept
#    for the sparse step: screen/dual_hopper_adaptive (beta never moved), screen/dual_hopper_ess
#    (ESS > 0.9 on >= 98.6% of iterations, so the guard has nothing to do).
# 2. The best mechanisms and their combination also on HalfCheetah-v5 (actor-only sync first):
python benchmarks/learning.py --tag 1M_screen --seeds 0 1 2 --configs screen/dual_hopper_actorsync_mixed \
  screen/dual_halfcheetah_actorsync screen/dual_halfcheetah_mixed
#    then:
#    add configs/screen/dual_halfcheetah_<mechanism>.yaml and dual_{hopper,halfcheetah}_combo.yaml.
# 3. (after issue 14 settles base.yaml's generic defaults) the chosen default as configs/dual_*.yaml:
#    TRPO and Dual TRPO on Hopper, Walker2d, HalfCheetah, Humanoid (v5), 1M frames, seeds 0-4,
#    eval.final_episodes=10; then python scripts/report.py runs/bench/<tag> (IQM + 95% CIs).
# 4. Bonus robustness: the chosen Dual and TRPO-EXP NRND at novelty.beta 0.1, 1, 5 on Walker2d, seeds 0-2.
# 5. Sparse: TRPO, TRPO-EXP (RND), the chosen Dual on cartpole-swingup_sparse (ar4 configs), 3M frames,
#    seeds 0-7 (TRPO-EXP 0-3); report.py --success cartpole-swingup_sparse=600;
#    python -m curiosity_rl.experiments.collapse runs/bench/<tag>/* --min-best 600.
