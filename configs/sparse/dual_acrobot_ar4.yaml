# Dual TRPO on acrobot-swingup_sparse with the settings shipped for cartpole-swingup_sparse
# (dual_cartpole_ar4.yaml): the report's sync plus the effective-sample-size guard
# (dual.ess_min) and the target collecting on 2 of the 8 env copies (dual.target_share).
base: task_acrobot_ar4.yaml
algorithm: dual_trpo
dual:
  ess_min: 0.9
  target_share: 0.25
