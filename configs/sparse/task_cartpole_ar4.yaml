# cartpole-swingup_sparse with the levers that moved it in the seed-0 probes (BENCHMARKS.md
# section 3, "Levers"): each action held for 4 simulator steps (dm-control's action repeat),
# 4096 simulator frames = 1024 policy steps per batch (8 copies x 128 steps, as on the dense
# tasks), and a trust region of 0.02. Frames still count simulator steps (500k).
base: task_cartpole.yaml
env:
  action_repeat: 4
collector:
  frames_per_batch: 4096
trpo:
  max_kl: 0.02
