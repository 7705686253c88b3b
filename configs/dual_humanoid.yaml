base: dual_base.yaml
env:
  name: Humanoid-v5
