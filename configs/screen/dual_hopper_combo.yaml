# Issue 16 screen: the three mechanisms that led the seed-0 screen, together: truncated-trace GAE
# for the target, actor-only sync, and the KL(mu || pi) penalty on mu's step.
base: base/dual_hopper.yaml  # dual_hopper.yaml as screened (its critic fit then)
dual:
  sync_kl: null  # no divergence bound, as when this screen ran (configs/dual_base.yaml ships 0.01 since session 7)
  target_value_estimator: traced_gae
  sync_critic: false
  behavior_kl_coef: 1.0
