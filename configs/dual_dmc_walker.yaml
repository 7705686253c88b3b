# dm-control walker-walk (1000-step episodes, reward in [0, 1] per step)
base: dual_base.yaml
env:
  backend: dmc
  name: walker-walk
  # num_envs 8 from base.yaml, in one in-process SyncVectorEnv: TRPO end to end 2,880 frames/s
  # against 844 for a single env (20k / 8k frames, this machine, 2026-12-13)
