# Dual TRPO on cartpole-swingup_sparse with the action-repeat levers (task_cartpole_ar4.yaml),
# plus two mechanisms on top of the report's sync (actor and critic every 10 iterations):
#   - the effective-sample-size guard: when the ESS of pi/mu on a batch falls below 0.9, the
#     target's trust region shrinks to max_kl * ESS / 0.9 (dual.ess_min; GePPO, Queeney et al. 2021).
#     Chosen on the 3M-frame screen with 4096-frame batches, seeds 0-1 (BENCHMARKS.md section 5,
#     session 9): guard best 816 / final 742 and best 743 / final 319; without it best 775 / final 376
#     and best 172 / final 151. With 8192-frame batches it acts on 0-3% of iterations.
#   - the target pi collects on 2 of the 8 env copies (dual.target_share 0.25), session 10:
#     3M frames, 8192 per batch, 8 seeds, 10 final episodes: ends >= 600 on 6 of 8 (705, 760, 766,
#     788, 757, 766; TRPO 4 of 8, the guard alone 4 of 8), reaches 600 on 6 (TRPO 5), median 1.62M
#     frames to the first success (TRPO 2.38M, the guard alone 0.95M), none lost. The two policies
#     stay close (median KL(pi || mu) <= 0.001 on 7 of 8 seeds), so which seeds succeed is largely
#     chance: 6 of 8 against 5 of 8 is no significant difference (Fisher's exact test p = 1.0).
# The dense default's bound (actor-only sync, sync_kl 0.01) never found the reward on seed 0 (best
# 135), so the sparse config keeps the report's sync; dual.variant: report drops both mechanisms.
base: task_cartpole_ar4.yaml
algorithm: dual_trpo
dual:
  ess_min: 0.9
  target_share: 0.25
