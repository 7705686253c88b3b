base: dual_base.yaml
env:
  name: HalfCheetah-v5
# HalfCheetah's own initial std exp(-0.5) = 0.61, as in configs/trpo_halfcheetah.yaml (whose comment
# says why). 1M frames, seeds 0-4: mean 5890, +23% on TRPO's 4788, none on its back
# (benchmarks/results/dual_final_shipped.md, gait_1M_final_hcstd.json; BENCHMARKS.md, "Dual TRPO
# against TRPO on the shipped configs").
model:
  init_log_std: -0.5
