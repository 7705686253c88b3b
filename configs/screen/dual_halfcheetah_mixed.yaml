# Issue 16 screen on HalfCheetah-v5: pi acting on 2 of the 8 env copies.
base: ../dual_halfcheetah.yaml
dual:
  sync_kl: null  # no divergence bound, as when this screen ran (configs/dual_base.yaml ships 0.01 since session 7)
  sync_critic: true  # the report's sync, as when this screen ran (configs/dual_base.yaml now ships false)
  target_share: 0.25
