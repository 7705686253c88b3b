# Issue 16 screen: configs/dual_hopper.yaml with the adaptive bonus weight. Its signal (the target's
# extrinsic advantages of mu's actions) needs a critic of pi's values, hence traced GAE with it.
base: base/dual_hopper.yaml  # dual_hopper.yaml as screened (its critic fit then)
dual:
  sync_kl: null  # no divergence bound, as when this screen ran (configs/dual_base.yaml ships 0.01 since session 7)
  sync_critic: true  # the report's sync, as when this screen ran (configs/dual_base.yaml now ships false)
  adaptive_beta: true
  target_value_estimator: traced_gae
