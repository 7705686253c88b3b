# SparseHalfCheetah-v5 (curiosity_rl.envs.sparse) past x = 20: reward 1 for every step on which the
# torso's x is past 20, else 0, so the return is the number of steps spent past it; 1000 steps per
# episode, no termination. The observation is HalfCheetah-v5's with the torso's x in front (18
# values), for every method. At VIME's threshold 5 in these 50 s episodes the initial policy is paid on
# 5.9% of episodes and plain TRPO solves the task; past 20 it is paid on none of 2000 and plain TRPO
# stays at 0 (BENCHMARKS.md, "Sparse rewards"). Success: a final return >= 500 (past x = 20 for half
# the episode).
base: sparse_base.yaml
env:
  backend: gym
  name: SparseHalfCheetah-v5
  sparse_threshold: 20.0
