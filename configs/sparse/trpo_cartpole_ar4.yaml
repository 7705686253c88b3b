base: task_cartpole_ar4.yaml
algorithm: trpo
