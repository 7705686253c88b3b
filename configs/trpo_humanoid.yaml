base: base.yaml
env:
  name: Humanoid-v5
  # Humanoid's own settings (issue 14's per-task rule; BENCHMARKS.md section 4, sessions 20-21):
  # reward scaling and sb3-contrib's trust region, a KL per action dimension (max_kl 0.01 and
  # cg_damping 0.1 per dimension: 0.17 and 1.7 on Humanoid's 17, summed). 1M frames, 10 final
  # deterministic episodes, this file (benchmarks/learning.py --tag 1M_final_humanoid): seeds 0-4
  # 935, 806, 737, 958, 923 (mean 872) against base.yaml's 662, 558, 369, 669, 574 (566); seeds 5-7
  # (session 23) 520, 671, 568; seeds 8-11 (session 26) 814, 561, 842, 1221: 796 on 12 seeds (median
  # 810), under the published 810 by its mean. sb3-contrib with the zoo's hyperparameters on the same
  # 12 seeds: 912 (median 760), Mann-Whitney p 0.59 (benchmarks/trpo_goals.py).
  # Neither change alone: seed 0 gives 631 (KL per dimension) and 486 (reward scaling) against 662
  # (benchmarks/trpo_ablation.py). Not generic: the KL per dimension costs
  # Ant-v5 at 100k (median 8 against 84) and Walker2d-v5 at 1M (mean 3633 against 3940).
  normalize_reward: true
trpo:
  kl_per_action_dim: true
