# Issue 16 screen on HalfCheetah-v5: pi acting on 2 of the 8 env copies.
base: ../dual_halfcheetah.yaml
dual:
  target_share: 0.25
