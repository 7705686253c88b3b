# Dual TRPO on cartpole-swingup_sparse with the action-repeat levers (task_cartpole_ar4.yaml),
# plus two mechanisms on top of the report's sync (actor and critic every 10 iterations):
#   - the effective-sample-size guard: when the ESS of pi/mu on a batch falls below 0.9, the
#     target's trust region shrinks to max_kl * ESS / 0.9 (dual.ess_min; GePPO, Queeney et al. 2021),
#     chosen on a two-seed 3M-frame screen with 4096-frame batches (seed 0 ends at 742 with it, 376
#     without: benchmarks/results/dual_sparse.md); at 8192 it acts on 0-3% of iterations (the runs
#     of benchmarks/results/learning/sparse_ar4_3M_share025/);
#   - the target pi collects on 2 of the 8 env copies (dual.target_share 0.25): 3M frames, 8 seeds,
#     ends >= 600 on 6 of 8 (TRPO 4, the guard alone 4). The two policies stay close, so which seeds
#     succeed is largely chance: 6 of 8 reach 600 against TRPO's 5, Fisher's exact test p = 1.0
#     (benchmarks/results/dual_sparse.md; BENCHMARKS.md, "Sparse rewards").
# The dense default's bound (actor-only sync, sync_kl 0.01) never found the reward on seed 0, so the
# sparse config keeps the report's sync; dual.variant: report drops both mechanisms.
base: task_cartpole_ar4.yaml
algorithm: dual_trpo
dual:
  ess_min: 0.9
  target_share: 0.25
