# Issue 16 screen: the three mechanisms that led the seed-0 screen, together: truncated-trace GAE
# for the target, actor-only sync, and the KL(mu || pi) penalty on mu's step.
base: ../dual_hopper.yaml
dual:
  target_value_estimator: traced_gae
  sync_critic: false
  behavior_kl_coef: 1.0
