# Issue 16 screen: configs/dual_hopper.yaml with one mechanism changed.
base: ../dual_hopper.yaml
dual:
  target_value_estimator: traced_gae
