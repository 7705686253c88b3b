base: base.yaml
env:
  name: Humanoid-v5
