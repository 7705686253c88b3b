base: base.yaml
env:
  name: HalfCheetah-v5
# HalfCheetah's own setting (issue 14's per-task rule; BENCHMARKS.md section 4, session 11): initial
# std exp(-0.5) = 0.61 instead of base.yaml's 1 (Tianshou's MuJoCo TRPO; Andrychowicz et al. 2020).
# At std 1 HalfCheetah runs often end on their back (~1,700 at 1M against ~5,000 upright): 500k
# frames, seeds 0-7, 4 of 8 TRPO and 4 of 8 Dual TRPO runs on their back; at 0.61 0 of 8 TRPO and 0
# of 4 Dual TRPO. At 1M, seeds 0-4 (BENCHMARKS.md section 4, session 12): TRPO 4140, 5696, 3739, 5650,
# 4715 (mean 4788, all upright; std 1 on these seeds: mean 3515, two on their back). Not the generic
# default: at 100k it costs Hopper-v5 (median 891 against 1391; sb3-contrib 1275) though it helps
# Ant-v5 (960 against 84).
model:
  init_log_std: -0.5
