# Issue 16 screen on HalfCheetah-v5 (session 8): the shipped Dual TRPO with a 10x smaller bonus,
# novelty.beta 0.01. On Hopper-v5 (session 7-8, seeds 0-2) it beat the shipped default by the
# mean of the last five evaluations (3240 against 2521; final 3014 against 2840), the rule for
# taking a Hopper screen to HalfCheetah, the task where Dual TRPO runs flip onto their back.
base: ../dual_halfcheetah.yaml
novelty:
  beta: 0.01
