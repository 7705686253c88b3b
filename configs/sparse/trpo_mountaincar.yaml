base: task_mountaincar.yaml
algorithm: trpo
