base: base.yaml
env:
  name: Ant-v5
# Ant's own setting (issue 14's per-task rule; BENCHMARKS.md section 4, sessions 15-16): initial std
# exp(-0.5) = 0.61 instead of base.yaml's 1, as HalfCheetah's. On Ant's 8 action dimensions std 1 pays
# a large control cost (0.5 * sum a^2 per step against a healthy reward of 1) that the policy spends
# most of a run unlearning. 1M frames, seeds 0-2 (`python benchmarks/trpo_ablation.py --budget 1M
# --candidates std-0.5 --tasks Ant-v5`): 2077, 2242, 2214 (mean 2177) against std 1's 384, 601, 1018
# (mean 668); still under the best published TRPO figure (4982). 100k frames, seeds 0-2
# (benchmarks/results/peers/100k_std-0.5/): 960, 580, 1026 (median 960) against std 1's median 84 and
# sb3-contrib's 28. Not the generic default: at 100k it costs Hopper-v5 (median 891 against 1391).
model:
  init_log_std: -0.5
