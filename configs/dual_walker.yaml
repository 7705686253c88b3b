base: dual_base.yaml
env:
  name: Walker2d-v5
