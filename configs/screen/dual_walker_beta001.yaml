# Issue 16 screen on Walker2d-v5 (session 8): the shipped Dual TRPO with a 10x smaller bonus, novelty.beta
# 0.01. Seeds 0-2: Hopper-v5 3593, 2507, 2942 (shipped 3404, 3528, 1588; last-5 mean 3240 against
# 2521); HalfCheetah-v5 6123, 3854, 1775 (shipped 1734, 1882, 1685, all on their back). Run on
# every dense task to decide whether it replaces beta 0.1 in configs/dual_base.yaml.
base: ../dual_walker.yaml
novelty:
  beta: 0.01
