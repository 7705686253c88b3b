# dm-control walker-walk (1000-step episodes, reward in [0, 1] per step)
base: base.yaml
env:
  backend: dmc
  name: walker-walk
  # one env: SerialEnv(8) of dm-control gave 235 frames/s end to end against 318 for a single
  # env (TRPO, 4096 frames, this machine, 2026-12-13); dm-control has no in-process vector env here
  num_envs: 1
