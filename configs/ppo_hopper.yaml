# The report's second baseline (Algorithm 2, PPO-Clip) with OpenAI Baselines' ppo2 MuJoCo
# defaults scaled to the TRPO batch: 1024 frames per batch, 10 epochs of 64-sample
# minibatches, lr 3e-4, clip 0.2, GAE lambda 0.95.
base: base.yaml
algorithm: ppo
env:
  name: Hopper-v5
value:
  lmbda: 0.95
