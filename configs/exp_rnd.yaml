# TRPO-EXP with Random Network Distillation (report 5.1.3), raw prediction error.
base: base.yaml
algorithm: trpo_exp
novelty:
  model: rnd
  normalization: none
