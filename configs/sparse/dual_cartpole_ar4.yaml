base: task_cartpole_ar4.yaml
algorithm: dual_trpo
