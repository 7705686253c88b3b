# Issue 16 screen: configs/dual_hopper.yaml with one mechanism changed.
base: ../dual_hopper.yaml
# screened on the generic critic fit, before dual_hopper.yaml had its own (issue 14, session 22)
value:
  epochs: 5
  minibatch_size: 64
dual:
  sync_kl: null  # no divergence bound, as when this screen ran (configs/dual_base.yaml ships 0.01 since session 7)
  sync_critic: true  # the report's sync, as when this screen ran (configs/dual_base.yaml now ships false)
  ess_min: 0.9
