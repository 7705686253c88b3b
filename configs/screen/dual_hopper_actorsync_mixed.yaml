# Issue 16 screen: the two mechanisms that reached TRPO's level on Hopper, together: actor-only
# sync and pi acting on 2 of the 8 env copies.
base: ../dual_hopper.yaml
# screened on the generic critic fit, before dual_hopper.yaml had its own (issue 14, session 22)
value:
  epochs: 5
  minibatch_size: 64
dual:
  sync_kl: null  # no divergence bound, as when this screen ran (configs/dual_base.yaml ships 0.01 since session 7)
  sync_critic: false
  target_share: 0.25
