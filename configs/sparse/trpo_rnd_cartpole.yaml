base: task_cartpole.yaml
algorithm: trpo_exp
