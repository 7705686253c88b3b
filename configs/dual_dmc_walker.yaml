# dm-control walker-walk (1000-step episodes, reward in [0, 1] per step)
base: dual_base.yaml
env:
  backend: dmc
  name: walker-walk
