# Dual TRPO (report ch. 6, Algorithm 4) with the RND bonus, as in the report's Table 6.1.
base: base.yaml
algorithm: dual_trpo
novelty:
  model: rnd
  normalization: none
