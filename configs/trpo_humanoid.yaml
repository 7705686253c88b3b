base: base.yaml
env:
  name: Humanoid-v5
  # Humanoid's own settings: reward scaling and sb3-contrib's trust region, a KL per action dimension
  # (max_kl 0.01 and cg_damping 0.1 per dimension: 0.17 and 1.7 on Humanoid's 17, summed); neither
  # alone lifts seed 0. 1M frames: mean 872 against base.yaml's 566 on seeds 0-4; 796 on 12 seeds
  # against 912 for sb3-contrib with the zoo's hyperparameters, p 0.59 (benchmarks/results/trpo_goals.md;
  # dual_final_shipped.md, dual_final.md, trpo_ablation/1M/table.md; BENCHMARKS.md, "TRPO against
  # sb3-contrib"). Not generic: the KL per dimension costs Ant-v5 at 100k and Walker2d-v5 at 1M.
  normalize_reward: true
trpo:
  kl_per_action_dim: true
