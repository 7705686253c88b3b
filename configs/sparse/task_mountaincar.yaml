# gymnasium MountainCarContinuous-v0: +100 at the goal, minus the squared action each step.
base: sparse_base.yaml
env:
  backend: gym
  name: MountainCarContinuous-v0
