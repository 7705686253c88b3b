# Issue 16 screen on HalfCheetah-v5: actor-only sync, the mechanism that closed the Hopper gap
# at 3 seeds (BENCHMARKS.md section 5).
base: ../dual_halfcheetah.yaml
dual:
  sync_critic: false
