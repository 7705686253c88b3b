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
# A sync copies the target's actor only; each critic keeps its own reward (the report's sync also
# copied the target's critic, a value of r alone, over the behaviour's, a value of r + beta*r_int).
# `dual.variant=report` runs the report's Algorithm 4 as first built. Besides the every-10 schedule,
# a sync also happens whenever the mean KL(pi || mu) on the batch exceeds 0.01 (the divergence
# bound): IQM of TRPO-normalised finals 1.01 with it against 0.80 without, 4 tasks, seeds 0-2
# (benchmarks/results/dual_screen_hopper.md, the "Dual actorsync" row; the 0.80: dual_final.md; the
# 1.01, not tabulated: the synckl runs of benchmarks/results/learning/1M_final_screen/, seeds 0-2).
dual:
  sync_critic: false
  sync_kl: 0.01
