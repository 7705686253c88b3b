base: dual_base.yaml
env:
  name: Hopper-v5
# trpo_hopper.yaml's critic fit (20 epochs of 128-sample minibatches, for both critics), so that
# Dual TRPO stands on the TRPO a Hopper user gets. 1M frames, seeds 0-4: mean 3030 against that
# TRPO's 2939, +3.1% (benchmarks/results/dual_final_shipped.md; BENCHMARKS.md, "Dual TRPO against
# TRPO on the shipped configs").
value:
  epochs: 20
  minibatch_size: 128
