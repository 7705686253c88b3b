base: exp_rnd.yaml
env:
  name: Humanoid-v5
