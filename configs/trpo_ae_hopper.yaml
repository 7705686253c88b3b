base: exp_ae.yaml
env:
  name: Hopper-v5
