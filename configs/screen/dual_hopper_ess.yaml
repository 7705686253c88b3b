# Issue 16 screen: configs/dual_hopper.yaml with one mechanism changed.
base: ../dual_hopper.yaml
dual:
  ess_min: 0.9
