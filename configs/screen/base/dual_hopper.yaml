# The Dual TRPO Hopper-v5 config every configs/screen/dual_hopper_*.yaml ran on: configs/dual_hopper.yaml
# with base.yaml's critic fit, 5 epochs of 64-sample minibatches; the Hopper file's own 20 x 128
# came after the screens (issue 14, session 22).
base: ../../dual_hopper.yaml
value:
  epochs: 5
  minibatch_size: 64
