# TRPO-EXP with the autoencoder novelty model (report 5.1.2), raw reconstruction error.
base: base.yaml
algorithm: trpo_exp
novelty:
  model: ae
  normalization: none
