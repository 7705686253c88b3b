# dm-control acrobot-swingup_sparse, the hard-exploration benchmark's stretch task: reward 1 only
# while the tip of the two-link pendulum (actuated at the elbow alone) is inside a small target
# above the shoulder, from a start hanging down, 1000 simulator steps per episode. The learner
# settings of task_cartpole_ar4.yaml (inherited), the task swapped: each action held for 4
# simulator steps, a trust region of 0.02, 8192 simulator frames (2048 policy steps) per batch.
# Nothing here was chosen on this task. Success threshold 400 (the tip in the target for 40% of
# the episode, pendulum's threshold); the benchmark runs 3M frames (BENCHMARKS.md, "Sparse rewards").
base: task_cartpole_ar4.yaml
env:
  name: acrobot-swingup_sparse
