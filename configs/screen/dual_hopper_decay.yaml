# Issue 16 screen on Hopper-v5 (session 7): the shipped Dual TRPO (sync_kl 0.01 since session 7) with the bonus annealed,
# novelty.beta_decay_frames 500000: beta falls linearly from 0.1 to 0 over the first half of the
# 1M-frame run, so mu explores early and, from 500k frames on, mu and pi step on the extrinsic
# reward alone from the same actor after every sync (nearly TRPO for the second half).
base: base/dual_hopper.yaml  # dual_hopper.yaml as screened (its critic fit then)
novelty:
  beta_decay_frames: 500000
