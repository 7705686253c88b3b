base: exp_nrnd.yaml
env:
  name: Walker2d-v5
