base: task_acrobot_ar4.yaml
algorithm: trpo_exp
