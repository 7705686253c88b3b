base: base.yaml
env:
  name: Ant-v5
# Initial std exp(-0.5) = 0.61 instead of base.yaml's 1, as HalfCheetah's: on Ant's 8 action
# dimensions std 1 pays a large control cost (0.5 * sum a^2 per step against a healthy reward of 1)
# that the policy spends most of a run unlearning. 1M frames, seeds 0-2: mean 2177 against std 1's
# 668, still under the published 4982 (benchmarks/results/trpo_ablation/1M/table.md, Ant-v5;
# trpo_goals.md; BENCHMARKS.md, "TRPO against sb3-contrib"). Not the generic default: at 100k it
# costs Hopper-v5.
model:
  init_log_std: -0.5
