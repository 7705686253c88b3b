base: dual_base.yaml
env:
  name: HalfCheetah-v5
# HalfCheetah's own initial std exp(-0.5) = 0.61, as in configs/trpo_halfcheetah.yaml (whose comment has
# the flip screen that chose it). At 1M, seeds 0-4, Dual TRPO 6861, 6149, 5792, 5773, 4874 (mean 5890,
# +23% on TRPO's 4788, none on its back; BENCHMARKS.md section 5, session 12).
model:
  init_log_std: -0.5
