base: exp_nrnd.yaml
env:
  name: Humanoid-v5
