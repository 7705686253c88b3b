base: exp_ae.yaml
env:
  name: HalfCheetah-v5
