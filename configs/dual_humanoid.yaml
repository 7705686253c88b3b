# Dual TRPO on Humanoid-v5, on Humanoid's TRPO settings (trpo_humanoid.yaml: reward scaling, a KL per
# action dimension) with Dual TRPO's own keys of dual_base.yaml.
base: dual_base.yaml
env:
  name: Humanoid-v5
  normalize_reward: true
trpo:
  kl_per_action_dim: true
