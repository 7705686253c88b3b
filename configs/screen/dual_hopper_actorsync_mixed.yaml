# Issue 16 screen: the two mechanisms that reached TRPO's level on Hopper, together: actor-only
# sync and pi acting on 2 of the 8 env copies.
base: ../dual_hopper.yaml
dual:
  sync_critic: false
  target_share: 0.25
