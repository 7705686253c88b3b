# Issue 16 screen: configs/dual_hopper.yaml with one mechanism changed.
base: ../dual_hopper.yaml
dual:
  target_share: 0.25
