base: exp_ae.yaml
env:
  name: Humanoid-v5
