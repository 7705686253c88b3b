base: exp_nrnd.yaml
env:
  name: HalfCheetah-v5
