base: exp_rnd.yaml
env:
  name: Walker2d-v5
