base: task_mountaincar.yaml
algorithm: trpo_exp
