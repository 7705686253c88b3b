base: base.yaml
env:
  name: Hopper-v5
# Hopper's own critic fit (issue 14's per-task rule; BENCHMARKS.md section 4, sessions 19 and 22):
# rl-baselines3-zoo's 20 epochs of 128-sample minibatches (base.yaml: 5 of 64). 1M frames, 10 final
# deterministic episodes, seeds 0-4, this file (benchmarks/learning.py --tag 1M_final_hopper):
# 3609, 3616, 1652, 2366, 3451 (mean 2939, median 3451) against base.yaml's 2055, 2399, 3634, 2387,
# 2217 (2539, 2387); benchmarks/trpo_ablation.py's critic20x128, seeds 0-4: 3159, 3580, 3524, 3515,
# 1224 (3000) against 2187, 2478, 3628, 1728, 2271 (2458). Over the 10 runs +19% by mean, and 7 of
# 10 pass 3100 against 2 of 10 (Hopper's runs either reach ~3500 or stall near 2000-2400; a
# rank test does not separate them, p = 0.21). Still under the published 3618. It costs ~20% of
# the frames/s (4x the regression steps' samples). Not generic: at 100k it misses Walker2d-v5's
# goal (BENCHMARKS.md section 4, session 14). Reward scaling instead (env.normalize_reward, the
# critic fit of base.yaml) learns alike: benchmarks/trpo_ablation.py, seeds 0-6, rscale 2994 (median
# 3190, one run under 2500) against critic20x128's 2903 (3510, two), p 0.80; it is 4-13% faster side by
# side. Not switched: it would need this file's and dual_hopper.yaml's 1M runs again, and it moves none
# of issue 14's verdicts (session 26).
value:
  epochs: 20
  minibatch_size: 128
