#!/usr/bin/env bash
# Session-4 A/B: end-to-end frames/s of the tree at ff104cd (git worktree add /work/wt_old ff104cd) against main,
# interleaved rounds. Result: benchmarks/results/throughput_2026-12-14_session4_ab.json
set -e
for r in 1 2 3; do for cfg in trpo_hopper dual_hopper; do for side in old main; do
  d=/work/wt_old; [ $side = main ] && d=/work/main
  rm -rf /tmp/ab_${side}_${cfg}
  (cd $d && PYTHONPATH=$d MUJOCO_GL=egl /work/main/.venv/bin/python scripts/train.py --config configs/$cfg.yaml collector.total_frames=40960 eval.every_frames=10000000 eval.episodes=1 logger.progress_bar=false output_dir=/tmp/ab_${side}_${cfg} $( [ $side = main ] && echo eval.final_sampled=false ) > /dev/null)
  echo "$r $cfg $side $(python3 -c "import json;print(json.load(open('/tmp/ab_${side}_${cfg}/summary.json'))['fps'])")"
done; done; done
