base: exp_rnd.yaml
env:
  name: HalfCheetah-v5
