base: exp_rnd.yaml
env:
  name: Hopper-v5
