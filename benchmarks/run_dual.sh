#!/usr/bin/env bash
# Issue 16's campaign ("Dual TRPO that pays"), in priority order; safe to rerun (finished runs
# are skipped, interrupted ones resume; two copies may share the queue, see learning.py).
# Start with: nohup bash benchmarks/run_dual.sh &   Table: python benchmarks/dual_screen.py
# Per-run JSON: benchmarks/results/learning/<tag>/; run dirs: runs/bench/<tag>/.
set -u
cd "$(dirname "$0")/.."
. .venv/bin/activate
export MUJOCO_GL=egl
# 1. Screening on Hopper-v5, 1M frames, seeds 0-2: every mechanism alone (configs/screen/),
#    against TRPO and the report's Dual TRPO (benchmarks/results/learning/1M/, same seeds).
#    Actor-only sync ran as `--set dual.sync_critic=false` under its own tag.
python benchmarks/learning.py --tag 1M_dual_actorsync --seeds 0 1 2 --configs dual_hopper --set dual.sync_critic=false
python benchmarks/learning.py --tag 1M_screen --seeds 0 1 2 --configs screen/dual_hopper_traced \
  screen/dual_hopper_klpen screen/dual_hopper_mixed screen/dual_hopper_combo
#    Ruled out on the dense tasks by seed 0 and their diagnostics (BENCHMARKS.md section 5), kept
#    for the sparse step: screen/dual_hopper_adaptive (beta never moved), screen/dual_hopper_ess
#    (ESS > 0.9 on >= 98.6% of iterations, so the guard has nothing to do).
# 2. The best mechanisms and their combination also on HalfCheetah-v5, and the EIPO-style
#    bonus constraint from returns (configs/screen/*_eipo.yaml; session 5):
python benchmarks/learning.py --tag 1M_screen --seeds 0 1 2 --configs screen/dual_halfcheetah_actorsync \
  screen/dual_halfcheetah_mixed screen/dual_halfcheetah_eipo screen/dual_hopper_eipo screen/dual_hopper_actorsync_mixed
#    beta = 0 on HalfCheetah: mu and pi then stay identical (ratio 1, KL 0 on every iteration),
#    so these runs are TRPO with another random stream: a measure of TRPO's own seed noise.
python benchmarks/learning.py --tag 1M_dual_beta0 --seeds 0 1 --configs dual_halfcheetah --set novelty.beta=0
#    actor-only sync every 5 iterations (how far the bonus may take mu from pi between syncs):
python benchmarks/learning.py --tag 1M_screen --seeds 0 1 2 --configs screen/dual_hopper_sync5 screen/dual_halfcheetah_sync5
# 3. Dense, the chosen default (configs/dual_base.yaml: actor-only sync) on issue 14's generic
#    defaults (configs/base.yaml): TRPO and Dual TRPO on Hopper, Walker2d, HalfCheetah, Humanoid
#    (v5), 1M frames, seeds 0-4, 10 final episodes; seeds outermost, so a partial campaign still
#    compares every config side by side. Then: python scripts/report.py runs/bench/1M_final
#    Session 7: TRPO on seeds 0-4; the session-6 Dual default (actor-only sync, no divergence bound,
#    pinned by dual.sync_kl=null) stopped at seeds 0-2 when sync_kl 0.01 replaced it (step 3b).
python benchmarks/learning.py --tag 1M_final --seeds 0 1 2 3 4 --set eval.final_episodes=10 \
  --configs trpo_hopper trpo_walker trpo_halfcheetah trpo_humanoid
python benchmarks/learning.py --tag 1M_final --seeds 0 1 2 --set eval.final_episodes=10 dual.sync_kl=null \
  --configs dual_hopper dual_walker dual_halfcheetah dual_humanoid
# 3b. Screens against step 3's runs (same seeds; python benchmarks/dual_final.py --screen-tag 1M_final_screen):
#     session 6, the divergence bound dual.sync_kl 0.01 on all four tasks (seeds 3-4 in session 7, when it
#     became the default: its 5-seed dense benchmark); session 7, on Hopper, the
#     smaller bonus (novelty.beta 0.01) and the bonus annealed to 0 by 500k frames.
python benchmarks/learning.py --tag 1M_final_screen --seeds 0 1 2 3 4 --set eval.final_episodes=10 eval.average_decay=0.9 \
  --configs screen/dual_hopper_synckl screen/dual_walker_synckl screen/dual_halfcheetah_synckl screen/dual_humanoid_synckl
python benchmarks/learning.py --tag 1M_final_screen --seeds 0 1 2 --set eval.final_episodes=10 eval.average_decay=0.9 \
  --configs screen/dual_hopper_decay screen/dual_hopper_beta001
#     session 8, on HalfCheetah (the flip task): the bonus switched on at 300k frames, once the gait is chosen
#     (seeds 0-2, where the shipped default ran on its back on all three; no weight-average evaluation):
python benchmarks/learning.py --tag 1M_final_screen --seeds 0 1 2 --set eval.final_episodes=10 \
  --configs screen/dual_halfcheetah_late
# From step 4 on every run also evaluates an EMA of the evaluated policy's weights (eval.average_decay
# 0.9, on the same starting states; eval_return_avg, final_avg_* in summary.json): a free paired
# screen of weight averaging against final-iterate dips. Training is unchanged by it.
# 4. Bonus robustness: the chosen Dual and TRPO-EXP NRND at novelty.beta 0.1, 1, 5 on Walker2d, seeds 0-2.
#    Dual at beta 0.1 (its default) is step 3b's screen/dual_walker_synckl s0-2 (sync_kl 0.01 is the
#    shipped default since session 7, so dual_walker at beta 1 and 5 below is the same config); TRPO-EXP
#    NRND reruns at 0.1 on the new generic defaults (section 1's 1M runs had GAE lambda 0.98).
python benchmarks/learning.py --tag 1M_beta0.1 --seeds 0 1 2 --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=0.1 \
  --configs trpo_nrnd_walker
for beta in 1 5; do
  python benchmarks/learning.py --tag 1M_beta$beta --seeds 0 1 2 --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=$beta \
    --configs dual_walker trpo_nrnd_walker
done
# 5. Sparse: TRPO, TRPO-EXP (RND), the chosen Dual on cartpole-swingup_sparse (ar4 configs), 3M frames,
#    seeds 0-7 (TRPO-EXP 0-3); report.py --success cartpole-swingup_sparse=600;
#    python -m curiosity_rl.experiments.collapse runs/bench/<tag>/* --min-best 600.
#    No weight-average evaluation here (session 8: no gain on 27 dense runs, and it doubles the
#    evaluation cost, which every 25k frames is a large share of a sparse run).
#    5b first (session 8): screen of the sparse Dual candidates, seeds 0-1, seeds outermost: the
#        shipped sparse config (the report's sync every 10), the ESS guard (section 3's collapse
#        had ESS 0.60), the dense default's sync (actor only, bound 0.01), then no scheduled sync
#        (mu keeps what it found; that collapse was a sync copying a broken target):
#        (The sparse configs of then: 4096 frames per batch and no guard, pinned below since session 9.)
S="eval.final_episodes=10"
B="collector.frames_per_batch=4096"
for s in 0 1; do
  python benchmarks/learning.py --tag sparse_ar4_3M --frames 3000000 --seeds $s --set $S $B dual.variant=report \
    --configs sparse/dual_cartpole_ar4
  python benchmarks/learning.py --tag sparse_ar4_3M_ess --frames 3000000 --seeds $s --set $S $B dual.ess_min=0.9 \
    --configs sparse/dual_cartpole_ar4
  python benchmarks/learning.py --tag sparse_ar4_3M_bound --frames 3000000 --seeds $s --set $S $B dual.ess_min=null \
    dual.sync_critic=false dual.sync_kl=0.01 --configs sparse/dual_cartpole_ar4
done
python benchmarks/learning.py --tag sparse_ar4_3M_nosync --frames 3000000 --seeds 0 1 --set $S $B dual.ess_min=null \
  dual.sync_every=null --configs sparse/dual_cartpole_ar4
#    5a. the runs that do not depend on the Dual decision (about 8-10 min each solo). Session 9 ran TRPO's
#        seeds 0-3 here and not TRPO-EXP's, nor nosync above: the campaign moved to 8192 frames (5c).
python benchmarks/learning.py --tag sparse_ar4_3M --frames 3000000 --seeds 0 1 2 3 --set $S $B \
  --configs sparse/trpo_cartpole_ar4 sparse/trpo_rnd_cartpole_ar4
#    5c (session 9). The ESS guard was chosen at 4096 frames per batch on seeds 0-1 and ships in
#        configs/sparse/dual_cartpole_ar4.yaml (the report's variant: --set dual.variant=report). The guard's
#        4096-frame runs (tag sparse_ar4_3M_ess, seeds 0-3) and TRPO's (sparse_ar4_3M, seeds 0-3) showed the
#        learner losing what it found; screens on top of the guard, seed 1 first (it lost its success):
#        max_kl 0.01 (seed 1 only: slower search, ruled out), beta decayed to 0 by 2M (seeds 1, 0: no better),
#        8192 frames per batch (seed 0 held 740-767). Then every method at 8192, which now ships in
#        configs/sparse/task_cartpole_ar4.yaml (these runs set it on the command line, before it shipped):
python benchmarks/learning.py --tag sparse_ar4_3M_ess --frames 3000000 --seeds 0 1 2 3 --set $S $B --configs sparse/dual_cartpole_ar4
python benchmarks/learning.py --tag sparse_ar4_3M_ess_kl001 --frames 3000000 --seeds 1 --set $S $B trpo.max_kl=0.01 --configs sparse/dual_cartpole_ar4
python benchmarks/learning.py --tag sparse_ar4_3M_ess_decay2M --frames 3000000 --seeds 1 0 --set $S \
  novelty.beta_decay_frames=2000000 $B --configs sparse/dual_cartpole_ar4
python benchmarks/learning.py --tag sparse_ar4_3M_ess_b8192 --frames 3000000 --seeds 0 1 2 3 4 5 6 7 --set $S \
  collector.frames_per_batch=8192 --configs sparse/dual_cartpole_ar4
python benchmarks/learning.py --tag sparse_ar4_3M_b8192 --frames 3000000 --seeds 0 1 2 3 4 5 6 7 --set $S \
  collector.frames_per_batch=8192 --configs sparse/trpo_cartpole_ar4
python benchmarks/learning.py --tag sparse_ar4_3M_b8192 --frames 3000000 --seeds 0 1 2 3 --set $S \
  collector.frames_per_batch=8192 --configs sparse/trpo_rnd_cartpole_ar4
#    5d (session 10). Why Dual TRPO misses seeds 1 and 5 at 8192: three settings on top of the shipped
#        config, screened on those two seeds. target_share 0.25 ran on all 8 seeds and ships in
#        configs/sparse/dual_cartpole_ar4.yaml; the entropy bonus stopped after seeds 0 and 2 (seed 0 lost what it
#        found: 713 -> 75), its seeds 3 4 6 7 not run.
python benchmarks/learning.py --tag sparse_ar4_3M_beta025 --frames 3000000 --seeds 1 5 --set $S novelty.beta=0.25 \
  --configs sparse/dual_cartpole_ar4
python benchmarks/learning.py --tag sparse_ar4_3M_share025 --frames 3000000 --seeds 1 5 0 2 3 4 6 7 --set $S \
  dual.target_share=0.25 --configs sparse/dual_cartpole_ar4
python benchmarks/learning.py --tag sparse_ar4_3M_ent001 --frames 3000000 --seeds 1 5 0 2 --set $S \
  dual.behavior_entropy_coef=0.01 dual.sync_log_std=false --configs sparse/dual_cartpole_ar4
#        the stretch task (pendulum-swingup, threshold 400; python benchmarks/dual_sparse.py --task pendulum)
python benchmarks/learning.py --tag sparse_pend_ar4_3M --frames 3000000 --seeds 0 1 2 3 --set $S \
  --configs sparse/trpo_pendulum_ar4 sparse/dual_pendulum_ar4
#    Table and goal: python benchmarks/dual_sparse.py --out benchmarks/results/dual_sparse.md
#    6 (session 11). HalfCheetah's flips: a 500k-frame, 8-seed posture screen (python benchmarks/gait.py <tag>) of
#        the initial std (std 1 = base.yaml; -0.5 = std 0.61, Tianshou's), TRPO and Dual TRPO; std 0.61 ships in
#        configs/{trpo,dual}_halfcheetah.yaml. Then HalfCheetah's dense row again on it, seeds 0-4 (the --set keeps
#        the tag's meaning; the other three tasks' rows stand: their configs did not change). Table: python
#        benchmarks/dual_final.py --tag 1M_final_hcstd --out benchmarks/results/dual_final_hcstd.md
#        (std 1: the runs were made before std 0.61 shipped in these files, so without the model.init_log_std=0.0)
python benchmarks/learning.py --set eval.final_episodes=5 model.init_log_std=0.0 --tag hc_flip_500k --frames 500000 \
  --seeds 0 1 2 3 4 5 6 7 --configs trpo_halfcheetah dual_halfcheetah
python benchmarks/learning.py --set eval.final_episodes=5 model.init_log_std=-0.5 --tag hc_flip_500k_std-0.5 \
  --frames 500000 --seeds 0 1 2 3 4 5 6 7 --configs trpo_halfcheetah dual_halfcheetah
python benchmarks/learning.py --set eval.final_episodes=10 model.init_log_std=-0.5 --tag 1M_final_hcstd \
  --seeds 0 1 2 3 4 --configs trpo_halfcheetah dual_halfcheetah
#    The goal on the shipped configs (each task's runs named in dual_final.py's SHIPPED):
#        python benchmarks/dual_final.py --shipped --out benchmarks/results/dual_final_shipped.md
# 7 (session 12). Bonus robustness (step 4) on seeds 3-4 as well (Dual at beta 0.1 = step 3b's synckl seeds 3-4):
for beta in 1 5; do
  python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=$beta --tag 1M_beta$beta \
    --seeds 3 4 --configs dual_walker trpo_nrnd_walker
done
python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=0.1 --tag 1M_beta0.1 \
  --seeds 3 4 --configs trpo_nrnd_walker
#    Table and goal: python benchmarks/dual_beta.py --out benchmarks/results/dual_beta.md
# 8 (session 13). The two best beta-5 screens of step 7 as candidate defaults, over the whole beta grid on
#    Walker2d-v5 (dual_beta.py CANDIDATES; seeds 0-2 first; sync_kl 0.005 stopped at 3 seeds, behind at beta 0.1):
for beta in 0.1 1 5; do
  python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=$beta \
    dual.behavior_kl_coef=1.0 --tag 1M_beta${beta}_klpen --seeds 0 1 2 3 4 --configs dual_walker
  python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=$beta \
    dual.sync_kl=0.005 --tag 1M_beta${beta}_synckl005 --seeds 0 1 2 --configs dual_walker
done
#    and the KL(mu||pi) penalty's dense rows (Walker2d's are its beta-0.1 runs above; TRPO's rows stand):
python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 dual.behavior_kl_coef=1.0 \
  --tag 1M_final_klpen --seeds 0 1 2 3 4 --configs dual_hopper dual_halfcheetah dual_humanoid
#    Tables: python benchmarks/dual_beta.py --out benchmarks/results/dual_beta.md
#            python benchmarks/dual_final.py --candidate klpen --out benchmarks/results/dual_final_klpen.md
# 9 (session 14). klpen's dense row above misses the dense goal on Humanoid-v5 (-10.7%), so the shipped Dual stays;
#    its bonus robustness on seeds 5-9 as well (5 seeds give a 95% CI ~30-40 points wide), beta 0.1 on the runs'
#    own screen file (the tag and stem of dual_beta.py SOURCES):
for seed in 5 6 7 8 9; do
  python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 --tag 1M_final_screen \
    --seeds $seed --configs screen/dual_walker_synckl
  for beta in 1 5; do
    python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=$beta \
      --tag 1M_beta$beta --seeds $seed --configs dual_walker
  done
done
#    Table: python benchmarks/dual_beta.py --out benchmarks/results/dual_beta.md
#    The KL(mu||pi) penalty with an adapted lambda (dual.behavior_kl_target, PPO's rule; session 14), screened first
#    on Humanoid-v5, where klpen's fixed lambda missed the dense goal (0.004: the KL(pi||mu) klpen held on Hopper and
#    Walker2d, median 0.0043-0.0052, against 0.0073 on Humanoid):
#    (tag 1M_screen_klada, seeds 0-1, ran on the first form, which measured the KL after pi's step too: dual_final.py
#    --candidate klada0; the form since then, right after mu's step:)
python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 dual.behavior_kl_coef=1.0 \
  dual.behavior_kl_target=0.004 --tag 1M_screen_klada2 --seeds 0 1 2 --configs dual_humanoid
#    Table: python benchmarks/dual_final.py --candidate klada
# 10 (session 15). The adaptive penalty's screen went on: Humanoid-v5 seed 2 above, then Walker2d-v5 at beta 5
#     (seeds 0-2), the rest of its beta grid (0.1 and 1) and a first dense screen on Hopper-v5 and HalfCheetah-v5,
#     seeds 0-2 each. Stopped there: Hopper-v5 -39% against TRPO on seeds 0-1 (-31% on 0-2) rules it out as a default (seeds 3-4
#     of the grid were not run). Then the shipped Dual's seed 6 at every beta (step 9's loop, seed 6).
K="dual.behavior_kl_coef=1.0 dual.behavior_kl_target=0.004"
for seed in 0 1 2; do
  for beta in 0.1 1 5; do
    python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=$beta $K \
      --tag 1M_beta${beta}_klada --seeds $seed --configs dual_walker
  done
done
python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 $K --tag 1M_final_klada \
  --seeds 0 1 2 --configs dual_hopper dual_halfcheetah
#    Tables: python benchmarks/dual_beta.py --out benchmarks/results/dual_beta.md --plot benchmarks/results/dual_beta.png
#            python benchmarks/dual_final.py --candidate klada --out benchmarks/results/dual_final_klada.md
# 11 (session 16). Screens on Walker2d-v5 at beta 5, where the shipped Dual falls (and at 0.1 for the last two):
#     (a) EIPO's constraint with its multiplier stepped in log space (dual.adaptive_beta_scale log: beta_eff =
#     beta * exp(-eta), eta = log(1 + alpha) moved by lr per iteration, so a large beta comes down as fast in ratio as
#     a small one), from the two policies' extrinsic episode returns (pi on 2 of the 8 copies). Seed 0 only: its
#     metrics.csv shows mu's returns level with pi's at beta 5, so the constraint hardly binds (beta_eff 3.6-5).
E="dual.target_share=0.25 dual.adaptive_beta=true dual.adaptive_beta_signal=returns dual.adaptive_beta_scale=log \
dual.adaptive_beta_alpha_max=1000"
python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=5 $E \
  --tag 1M_beta5_eipolog --seeds 0 --configs dual_walker
#     (b) the target's advantages and critic targets from GAE with traces cut by min(1, pi/mu) (traced_gae, the
#     off-policy correction mechanism 2 names; never run on the shipped sync_kl Dual or at beta 5), seeds 0-2;
#     (c) pi on 2 of the 8 copies (target_share 0.25) at beta 0.1, the other end of its beta-5 screen (step 7).
for seed in 0 1 2; do
  python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=5 \
    dual.target_value_estimator=traced_gae --tag 1M_beta5_traced --seeds $seed --configs dual_walker
  python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=0.1 \
    dual.target_share=0.25 --tag 1M_beta0.1_share025 --seeds $seed --configs dual_walker
done
#     (d) anchored exploration (dual.behavior_anchor: pi steps first, mu restarts from pi's new actor and takes
#     one bonus step, so the collecting policy is always within max_kl of pi whatever beta is; no syncs), at beta 5
#     and 0.1, seeds 0-2:
A="dual.behavior_anchor=true dual.sync_every=null dual.sync_kl=null"
for seed in 0 1 2; do
  for beta in 5 0.1; do
    python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=$beta $A \
      --tag 1M_beta${beta}_anchor --seeds $seed --configs dual_walker
  done
done
#     (e) a first probe of the anchor with mu's own radius 0.003 (dual.behavior_max_kl), seeds 0-1 at beta 5 and 0.1:
for seed in 0 1; do
  for beta in 5 0.1; do
    python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=$beta $A \
      dual.behavior_max_kl=0.003 --tag 1M_beta${beta}_anchor003 --seeds $seed --configs dual_walker
  done
done
#     and seeds 5-6 of klpen's grid (step 8's loop), seed 7 of the shipped Dual at beta 0.1 (step 9's loop; beta 5 not run).
#    Table: python benchmarks/dual_beta.py --out benchmarks/results/dual_beta.md --plot benchmarks/results/dual_beta.png
# 12 (session 17). (a) The small-radius anchor over the grid: seed 2 at beta 5 and 0.1, beta 1 seeds 0-2, seeds 3-4
#     at beta 0.1 and 5 (it costs beta 0.1: -33% on seeds 0-4; stopped there);
for run in "5 2" "0.1 2" "1 0" "1 1" "1 2" "0.1 3" "5 3" "0.1 4" "5 4"; do
  set -- $run
  python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=$1 $A \
    dual.behavior_max_kl=0.003 --tag 1M_beta$1_anchor003 --seeds $2 --configs dual_walker
done
#     (b) the bonus annealed linearly to 0 by 500k frames (novelty.beta_decay_frames, built in session 7 and screened
#     then on Hopper at beta 0.1 only), at beta 5 first, then 0.1 and 1, seeds 0-4; (c) its Hopper screen's seeds 3-4.
for seed in 0 1 2 3 4; do
  for beta in 5 0.1 1; do
    python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=$beta \
      novelty.beta_decay_frames=500000 --tag 1M_beta${beta}_decay --seeds $seed --configs dual_walker
  done
done
python benchmarks/learning.py --tag 1M_final_screen --seeds 3 4 --set eval.final_episodes=10 eval.average_decay=0.9 \
  --configs screen/dual_hopper_decay
#    Tables: python benchmarks/dual_beta.py --out benchmarks/results/dual_beta.md --plot benchmarks/results/dual_beta.png
#            python benchmarks/dual_final.py --candidate decay --out benchmarks/results/dual_final_decay.md
# 13 (session 18). (a) decay's dense rows on HalfCheetah-v5 and Humanoid-v5, seeds 0-4 (Humanoid -7.1%: it misses the
#     dense goal; IQM 1.07 against the shipped Dual's 1.19, so not a default);
python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta_decay_frames=500000 \
  --tag 1M_final_decay --seeds 0 1 2 3 4 --configs dual_humanoid dual_halfcheetah
#     (b) the annealing stretched over the whole run (beta_decay_frames 1M), Walker2d-v5 at beta 5 and 0.1, seeds 0-2.
for seed in 0 1 2; do
  for beta in 5 0.1; do
    python benchmarks/learning.py --set eval.final_episodes=10 eval.average_decay=0.9 novelty.beta=$beta \
      novelty.beta_decay_frames=1000000 --tag 1M_beta${beta}_decay1m --seeds $seed --configs dual_walker
  done
done
#    Tables: python benchmarks/dual_final.py --candidate decay --out benchmarks/results/dual_final_decay.md
#            python benchmarks/dual_beta.py --out benchmarks/results/dual_beta.md --plot benchmarks/results/dual_beta.png
