# Issue 16 screen on Hopper-v5: the bonus as a constraint (EIPO), measured on returns: pi acts on
# 2 of the 8 env copies, beta_eff = beta / (1 + alpha) with alpha raised while mu's extrinsic
# episode returns trail pi's by more than 5% (dual.adaptive_beta_signal: returns); actor-only sync.
base: base/dual_hopper.yaml  # dual_hopper.yaml as screened (its critic fit then)
dual:
  sync_kl: null  # no divergence bound, as when this screen ran (configs/dual_base.yaml ships 0.01 since session 7)
  sync_critic: false
  target_share: 0.25
  adaptive_beta: true
  adaptive_beta_signal: returns
