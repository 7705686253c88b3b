base: dual_base.yaml
env:
  name: Hopper-v5
# trpo_hopper.yaml's critic fit (issue 14, session 22), so that Dual TRPO stands on the TRPO a
# Hopper user gets: 20 epochs of 128-sample minibatches, for both critics. 1M frames, 10 final
# deterministic episodes, seeds 0-4 (benchmarks/learning.py --tag 1M_final_hopper): 3519, 3478,
# 1766, 3074, 3315 (mean 3030) against TRPO's 3609, 3616, 1652, 2366, 3451 (2939), +3.1%; on the
# generic critic fit it was 2801 against 2539 (BENCHMARKS.md section 4, session 22).
value:
  epochs: 20
  minibatch_size: 128
