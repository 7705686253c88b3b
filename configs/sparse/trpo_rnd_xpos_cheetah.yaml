# TRPO-EXP with the RND bonus on the torso's x alone (novelty.features: [0], the first value of
# SparseHalfCheetah-v5's observation): the novelty model sees where the cheetah is, not how it
# moves, so the non-episodic intrinsic return pays for reaching x positions never seen before.
# The policy and both critics still see the whole observation. Past x = 20 in 1000 steps: on
# the choosing seeds, the bonus on the whole observation reached it on 1 of 2 seeds, on features
# 1-17 (all but x) on both but held it on neither, on x alone on seeds 0-3 and held it. On the
# held-out seeds 10-17 (1M frames): 4 of 8 end past it, TRPO 0 of 8 (Fisher p 0.038); the other
# four ran backwards, as a new x pays on either side (BENCHMARKS.md, "Sparse rewards"). A
# task-specific choice: which feature is the position is the user's to give.
base: trpo_rnd_cheetah.yaml
novelty:
  features: [0]
