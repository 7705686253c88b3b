base: base.yaml
env:
  name: Hopper-v5
