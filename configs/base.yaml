# Shared base of every config: the report's baseline, OpenAI Baselines' trpo_mpi defaults
# (max_kl 0.01, cg_iters 10, cg_damping 0.1, gamma 0.99, 1024 frames per batch, 5 value epochs
# at lr 1e-3 with minibatches of 64, observation normalisation), except GAE lambda (below).
# Files for one (algorithm, task) say only what differs: `base: base.yaml` plus a few keys.
algorithm: trpo
seed: 0
torch_threads: 1
env:
  backend: gym
  name: Hopper-v5
  # 8 copies in one in-process gymnasium SyncVectorEnv (vectorization auto = gym_sync, for
  # dm-control tasks too, through a flat-observation adapter; serial = TorchRL SerialEnv);
  # each 1024-frame batch = 8 segments of 128 steps, GAE bootstrapped at segment ends.
  # End-to-end TRPO Hopper-v5, 51200 frames, this 2-core machine (2 runs): num_envs=1 820,
  # 4 1777, 8 2508/2872, 16 3545/3284, 32 3280 frames/s.
  # 16 is ~25% faster than 8 but halves the segments to 64 steps (~2 GAE horizons of
  # 1/(1-0.99*0.98) = 34 steps); 8 keeps ~3x the single-env speed with 128-step segments.
  num_envs: 8
  vectorization: auto
  normalize_obs: true
  normalize_reward: false
collector:
  total_frames: 1000000
  frames_per_batch: 1024
  engine: auto  # VectorCollector on the in-process vector env, else TorchRL's Collector: equal batches
model:
  hidden_sizes: [64, 64]
  activation: tanh
  init_log_std: 0.0
trpo:
  max_kl: 0.01
  cg_iters: 10
  cg_damping: 0.1
  backtrack_coef: 0.8
  max_backtracks: 10
  normalize_advantage: true
value:
  gamma: 0.99
  # 0.95 (sb3-contrib's and rl-baselines3-zoo's value), not trpo_mpi's 0.98: at 100k frames it puts
  # our median at or above sb3-contrib's default TRPO on all 8 MuJoCo tasks of benchmarks/peers.py
  # (5 of 8 with 0.98), though Hopper-v5 falls from 2854 to 1391, sb3-contrib 1275. Measured by
  # benchmarks/trpo_ablation.py (benchmarks/results/trpo_ablation/100k/table.md) and peers.py
  # (benchmarks/results/peers/100k/table.md; λ 0.98: peers/100k_lmbda098/table.md); BENCHMARKS.md,
  # "TRPO against sb3-contrib".
  lmbda: 0.95
  lr: 1.0e-3
  epochs: 5
  minibatch_size: 64
eval:
  episodes: 5
  every_frames: 50000
checkpoint:
  every_iterations: 10
# Novelty bonus (used by trpo_exp and dual_trpo only). beta = 0.1 keeps the bonus at a few
# percent of the dense locomotion rewards (RND's raw error starts near 1-2 per step and
# decays as the predictor learns; Hopper's extrinsic reward is ~1-3 per step). Not tuned.
novelty:
  model: rnd
  beta: 0.1
  normalization: none
  hidden_sizes: [64, 64]
  embedding_dim: 64
  lr: 1.0e-4
  update_every: 1
  update_epochs: 1
  update_fraction: 0.25
# Dual TRPO: the report syncs "every few iterations" without a number; 10 is our choice.
dual:
  sync_every: 10
  target_value_estimator: gae
