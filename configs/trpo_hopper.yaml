base: base.yaml
env:
  name: Hopper-v5
# Hopper's own critic fit: rl-baselines3-zoo's 20 epochs of 128-sample minibatches (base.yaml: 5 of
# 64). Hopper's runs either reach ~3500 or stall near 2000; at 1M, 7 of 10 runs with this fit pass
# 3100 against 2 of 10 (seeds 0-4: mean 2939 against 2539), at ~20% of the frames/s
# (benchmarks/results/trpo_goals.md, dual_final.md, and trpo_ablation/1M/table.md's Hopper-v5 rows
# critic20x128 and base; the cost: update_cost_2026-12-20.json, update_cost_2026-12-20T0005.json).
# Not generic: at 100k it misses Walker2d-v5's goal. Reward scaling (env.normalize_reward) learns
# alike and is faster; not switched, as it moves no goal's verdict (trpo_ablation/1M/table.md,
# Hopper-v5 rows rscale and critic20x128; BENCHMARKS.md, "TRPO against sb3-contrib").
value:
  epochs: 20
  minibatch_size: 128
