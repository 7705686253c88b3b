# Issue 16 screen: configs/dual_hopper.yaml with one mechanism changed.
base: ../dual_hopper.yaml
dual:
  sync_critic: false
