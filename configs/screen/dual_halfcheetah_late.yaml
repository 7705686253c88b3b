# Issue 16 screen on HalfCheetah-v5 (session 8): the shipped Dual TRPO with the bonus switched on
# late, novelty.beta_start_frames 300000. HalfCheetah runs seem to choose running upright or on
# their back early (every upright run of 1M_final / 1M_final_screen passed 2,200 by 200k-450k
# frames), and Dual TRPO runs end on their back more often than TRPO's (BENCHMARKS.md section 5:
# 14 of 21 against 5 of 17 at seeds 0-2). With beta = 0 until 300k frames mu and pi take TRPO's
# steps while the gait is chosen; the bonus explores from there on. Seeds 0-2 (session 8):
# 1691, 5698, 1824, two of three on their back: no remedy.
base: ../dual_halfcheetah.yaml
novelty:
  beta_start_frames: 300000
