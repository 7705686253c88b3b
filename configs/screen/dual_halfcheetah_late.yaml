# Issue 16 screen on HalfCheetah-v5 (session 8): the shipped Dual TRPO with the bonus switched on
# late, novelty.beta_start_frames 300000. HalfCheetah runs settle into running upright or on
# their back within the first 100k-300k frames (evaluation curves of 1M_final and
# 1M_final_screen), and Dual TRPO runs end on their back more often than TRPO's (BENCHMARKS.md
# section 5: 14 of 21 against 5 of 17 at seeds 0-2). With beta = 0 until 300k frames mu and pi
# take TRPO's steps while the gait is chosen; the bonus explores from there on.
base: ../dual_halfcheetah.yaml
novelty:
  beta_start_frames: 300000
