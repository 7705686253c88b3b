base: dual_base.yaml
env:
  name: Hopper-v5
