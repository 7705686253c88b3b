# Issue 16 screen on Hopper-v5 (item 0's third suspect, never screened before session 7): the
# shipped Dual TRPO (sync_kl 0.01 since session 7) with a 10x smaller bonus, novelty.beta 0.01 instead of 0.1. With beta = 0 Dual
# TRPO is TRPO (BENCHMARKS.md section 5, beta0); this asks whether a bonus ten times weaker keeps
# mu close enough to pi to cost nothing while it still shapes mu's data.
base: base/dual_hopper.yaml  # dual_hopper.yaml as screened (its critic fit then)
novelty:
  beta: 0.01
