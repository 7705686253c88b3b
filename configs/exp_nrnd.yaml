# TRPO-EXP with RND and the bonus divided by a running std of intrinsic rewards (NRND).
base: base.yaml
algorithm: trpo_exp
novelty:
  model: rnd
  normalization: reward_std
