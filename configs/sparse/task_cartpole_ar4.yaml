# cartpole-swingup_sparse with the levers that moved it (BENCHMARKS.md sections 3 and 5): each
# action held for 4 simulator steps (dm-control's action repeat), a trust region of 0.02, and
# 8192 simulator frames = 2048 policy steps per batch (8 copies x 256 steps: about one whole
# 250-step episode per copy). Frames still count simulator steps (500k by default; issue 16 runs 3M).
# The batch was 4096 (section 3's 500k probes) until session 9. At 3M frames, 10 final episodes,
# BENCHMARKS.md section 5 "Session 9" (python benchmarks/dual_sparse.py):
#   4096: TRPO ends >= 600 on 0 of 4 seeds (1 found it and lost it: best 739, final 168);
#         Dual TRPO + ESS guard on 1 of 4 (3 found it, 2 lost it: 743 -> 319, 795 -> 58);
#   8192: TRPO on 4 of 8 (5 found it), Dual TRPO + ESS guard on 4 of 8 (4 found it);
#         no seed of either lost what it found.
base: task_cartpole.yaml
env:
  action_repeat: 4
collector:
  frames_per_batch: 8192
trpo:
  max_kl: 0.02
