#!/usr/bin/env bash
# The learning benchmarks of BENCHMARKS.md, in priority order; safe to rerun (finished runs
# are skipped, interrupted ones resume). Start with: nohup bash benchmarks/run_all.sh &
# Two copies may run side by side (a 2-core machine): each skips the runs the other holds
# (benchmarks/learning.py's per-run lock), so together they walk the queue twice as fast.
set -u
cd "$(dirname "$0")/.."
. .venv/bin/activate
export MUJOCO_GL=egl
CORE="trpo_hopper trpo_walker dual_hopper dual_walker trpo_halfcheetah dual_halfcheetah"
EXP="trpo_rnd_hopper trpo_ae_hopper trpo_rnd_walker trpo_ae_walker trpo_rnd_halfcheetah trpo_ae_halfcheetah"
NRND="trpo_nrnd_hopper trpo_nrnd_walker trpo_nrnd_halfcheetah"
# 1. TRPO and Dual TRPO side by side on three tasks, three seeds (issues 3 and 5)
python benchmarks/learning.py --tag 1M --seeds 0 1 2 --configs $CORE
# 2. TRPO-EXP AE and RND, the other two columns of the report's Table 6.1 (issue 4): two seeds first
python benchmarks/learning.py --tag 1M --seeds 0 1 --configs $EXP
# 3. TRPO-EXP NRND (reward_std normalisation), one seed, then the third seed of everything
python benchmarks/learning.py --tag 1M --seeds 0 --configs $NRND
python benchmarks/learning.py --tag 1M --seeds 2 --configs $EXP
python benchmarks/learning.py --tag 1M --seeds 1 2 --configs $NRND
# 4. Humanoid-v5, the report's fourth task (issue 5), seed 0 of TRPO and Dual TRPO
python benchmarks/learning.py --tag 1M --seeds 0 --configs trpo_humanoid dual_humanoid
# 5. Humanoid-v5 seeds 1 and 2 of TRPO and Dual TRPO, then TRPO-EXP AE and RND on Humanoid (issue 5)
python benchmarks/learning.py --tag 1M --seeds 1 2 --configs trpo_humanoid dual_humanoid
python benchmarks/learning.py --tag 1M --seeds 0 1 2 --configs trpo_rnd_humanoid trpo_ae_humanoid
