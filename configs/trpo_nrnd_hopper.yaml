base: exp_nrnd.yaml
env:
  name: Hopper-v5
