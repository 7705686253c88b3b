base: dual_base.yaml
env:
  name: HalfCheetah-v5
