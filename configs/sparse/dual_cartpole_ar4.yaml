# Dual TRPO on cartpole-swingup_sparse with the action-repeat levers (task_cartpole_ar4.yaml),
# plus the effective-sample-size guard: when the ESS of π/μ on a batch falls below 0.9, the
# target's trust region shrinks to max_kl * ESS / 0.9 (dual.ess_min; GePPO, Queeney et al. 2021).
# Chosen over the report's sync alone on the 3M-frame screen with 4096-frame batches, seeds 0-1
# (BENCHMARKS.md section 5, session 9): guard best 816 / final 742 and best 743 / final 319;
# without it best 775 / final 376 and best 172 / final 151. With 8192-frame batches the guard
# acts on 0.3-1.4% of iterations (minimum ESS 0.82-0.88; 1-3% at 4096). The dense default's bound
# (actor-only sync, sync_kl 0.01) never found the reward on seed 0 (best 135), so the sparse config
# keeps the report's sync (actor and critic every 10 iterations); dual.variant: report drops the guard.
base: task_cartpole_ar4.yaml
algorithm: dual_trpo
dual:
  ess_min: 0.9
