# Dual TRPO on pendulum-swingup with the settings shipped for cartpole-swingup_sparse
# (dual_cartpole_ar4.yaml): the report's sync plus the effective-sample-size guard (dual.ess_min).
base: task_pendulum_ar4.yaml
algorithm: dual_trpo
dual:
  ess_min: 0.9
