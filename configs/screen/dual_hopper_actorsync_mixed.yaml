# Issue 16 screen: the two mechanisms that reached TRPO's level on Hopper, together: actor-only
# sync and pi acting on 2 of the 8 env copies.
base: base/dual_hopper.yaml  # dual_hopper.yaml as screened (its critic fit then)
dual:
  sync_kl: null  # no divergence bound, as when this screen ran (configs/dual_base.yaml ships 0.01 since session 7)
  sync_critic: false
  target_share: 0.25
