# dm-control cartpole-swingup_sparse: reward 1 only when the pole is up and centred.
base: sparse_base.yaml
env:
  backend: dmc
  name: cartpole-swingup_sparse
