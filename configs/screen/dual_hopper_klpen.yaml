# Issue 16 screen: configs/dual_hopper.yaml with one mechanism changed.
base: base/dual_hopper.yaml  # dual_hopper.yaml as screened (its critic fit then)
dual:
  sync_kl: null  # no divergence bound, as when this screen ran (configs/dual_base.yaml ships 0.01 since session 7)
  sync_critic: true  # the report's sync, as when this screen ran (configs/dual_base.yaml now ships false)
  behavior_kl_coef: 1.0
