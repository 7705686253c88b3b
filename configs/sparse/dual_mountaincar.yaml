base: task_mountaincar.yaml
algorithm: dual_trpo
