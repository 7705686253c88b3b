# Dual TRPO (report ch. 6, Algorithm 4) with the RND bonus of the report's Table 6.1.
# The bonus is divided by a running std of intrinsic rewards (NRND): measured on Hopper-v5,
# the raw RND error falls from ~0.04 to ~0.002 per step within 200k frames, so beta*r_int
# with beta = 0.1 is ~1e-4 of the extrinsic reward and the behaviour policy stays equal to
# the target (KL(pi||mu) ~ 1e-8 per iteration): Dual TRPO degenerates to TRPO. Normalised,
# beta*r_int is ~0.1-0.2 per step, a few percent of Hopper's reward.
base: base.yaml
algorithm: dual_trpo
novelty:
  model: rnd
  normalization: reward_std
# Issue 16's measured default (BENCHMARKS.md section 5): a sync copies the target's actor only;
# each critic keeps its own reward (the report's sync also copied the target's critic, a value of
# r alone, over the behaviour's, a value of r + beta*r_int). Hopper-v5, 1M frames, seeds 0-2:
# 3579, 3333, 3714 (TRPO 3219, 2964, 3634; the report's sync 1797, 3353, 1453).
# `dual.variant=report` runs the report's Algorithm 4 as first built.
# Session 7 (BENCHMARKS.md section 5, "Session 7"): a sync also happens whenever the mean
# KL(pi || mu) on the batch exceeds 0.01 (divergence bound, issue 16 item 1). 1M frames, seeds 0-2,
# final return vs the actor-only sync without the bound: Hopper 2840 vs 2298, Walker2d 4399 vs
# 2741, Humanoid 644 vs 526, HalfCheetah 1767 vs 3165 (all three seeds on their back; TRPO 1 of 3
# at these seeds); IQM of TRPO-normalised finals 1.01 vs 0.80 (TRPO 1.03). The bound syncs every
# ~3 iterations on Hopper/Humanoid and ~7 on HalfCheetah, on top of the every-10 schedule.
dual:
  sync_critic: false
  sync_kl: 0.01
