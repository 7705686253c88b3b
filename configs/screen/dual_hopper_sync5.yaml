# Issue 16 screen on Hopper-v5: actor-only sync every 5 iterations instead of 10. With an
# actor-only sync every iteration, mu collects as pi and Dual TRPO is TRPO; sync_every sets how
# far the bonus may take mu from pi between syncs.
base: base/dual_hopper.yaml  # dual_hopper.yaml as screened (its critic fit then)
dual:
  sync_kl: null  # no divergence bound, as when this screen ran (configs/dual_base.yaml ships 0.01 since session 7)
  sync_critic: false
  sync_every: 5
