base: task_pendulum_ar4.yaml
algorithm: trpo
