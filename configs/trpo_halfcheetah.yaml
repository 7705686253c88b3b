base: base.yaml
env:
  name: HalfCheetah-v5
# Initial std exp(-0.5) = 0.61 instead of base.yaml's 1 (Tianshou's MuJoCo TRPO; Andrychowicz et al.
# 2020): at std 1 half the HalfCheetah runs end on their back (~1,700 at 1M against ~5,000 upright),
# at 0.61 none did. 1M frames, seeds 0-4: mean 4788, all upright, above the published 4471
# (the flip screen: benchmarks/results/gait_hc_flip_500k.json and gait_hc_flip_500k_std-0.5.json;
# trpo_goals.md and gait_1M_final_hcstd.json; BENCHMARKS.md, "TRPO against sb3-contrib"). Not the
# generic default: at 100k it costs Hopper-v5.
model:
  init_log_std: -0.5
