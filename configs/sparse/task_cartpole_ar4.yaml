# cartpole-swingup_sparse with the levers that moved it (the seed-0 probes of
# benchmarks/results/learning/probe_ar4*/, and benchmarks/results/dual_sparse.md; BENCHMARKS.md,
# "Sparse rewards"): each action held for 4 simulator steps (dm-control's action repeat), a trust
# region of 0.02, and 8192 simulator frames = 2048 policy steps per batch (8 copies x 256 steps:
# about one whole 250-step episode per copy). Frames still count simulator steps (500k by default;
# the sparse benchmark runs 3M). At 3M frames, batches of 4096 lost what they found (2 of Dual
# TRPO's 3 successes, TRPO's one); at 8192 no seed did (benchmarks/results/dual_sparse.md;
# BENCHMARKS.md, "Sparse rewards").
base: task_cartpole.yaml
env:
  action_repeat: 4
collector:
  frames_per_batch: 8192
trpo:
  max_kl: 0.02
