base: task_cartpole.yaml
algorithm: dual_trpo
