# Issue 16 screen: the three mechanisms that led the seed-0 screen, together: truncated-trace GAE
# for the target, actor-only sync, and the KL(mu || pi) penalty on mu's step.
base: ../dual_hopper.yaml
# screened on the generic critic fit, before dual_hopper.yaml had its own (issue 14, session 22)
value:
  epochs: 5
  minibatch_size: 64
dual:
  sync_kl: null  # no divergence bound, as when this screen ran (configs/dual_base.yaml ships 0.01 since session 7)
  target_value_estimator: traced_gae
  sync_critic: false
  behavior_kl_coef: 1.0
