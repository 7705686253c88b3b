base: base.yaml
env:
  name: HalfCheetah-v5
