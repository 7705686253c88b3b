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
