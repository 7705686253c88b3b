# Issue 16 screen (session 6; shipped in configs/dual_base.yaml since session 7, so this file
# now equals the task config and records the runs of tag 1M_final_screen) on Hopper-v5: the shipped Dual TRPO (actor-only sync every 10 iterations) with a
# divergence bound, dual.sync_kl 0.01: also sync whenever the mean KL(pi || mu) on the batch
# exceeds 0.01 (item 1 of the issue, never benchmarked on the dense tasks). In the 1M_final runs
# KL(pi || mu) grows by about 0.004 per iteration after a sync on Humanoid and Hopper, 0.002 on
# Walker2d and 0.0014 on HalfCheetah (seed 0); the bound syncs every ~3 iterations on the first two
# and every ~7 on HalfCheetah.
base: base/dual_hopper.yaml  # dual_hopper.yaml as screened (its critic fit then)
dual:
  sync_kl: 0.01
