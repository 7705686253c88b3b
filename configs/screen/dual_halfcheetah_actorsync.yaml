# Issue 16 screen on HalfCheetah-v5: actor-only sync, the mechanism that closed the Hopper gap
# at 3 seeds (BENCHMARKS.md section 5).
base: ../dual_halfcheetah.yaml
dual:
  sync_kl: null  # no divergence bound, as when this screen ran (configs/dual_base.yaml ships 0.01 since session 7)
  sync_critic: false
