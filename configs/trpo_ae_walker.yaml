base: exp_ae.yaml
env:
  name: Walker2d-v5
