#!/usr/bin/env bash
# One benchmark lane: runs the lines of a queue file, one at a time, in order, until a line reads STOP.
#
#   nohup bash benchmarks/queue_worker.sh /work/lanes/qa.txt > /work/lanes/wa.log 2>&1 &
#
# Each line is a shell command (e.g. `cd REPO && MUJOCO_GL=egl .venv/bin/python benchmarks/learning.py
# --tag 1M_final --configs trpo_walker --seeds 5`). A line is removed from the file when it starts, under
# an flock on <queue>.lock, so commands can be appended, reordered or dropped while the lane runs, and
# two lanes may share one queue (a 2-core machine runs two side by side). An empty queue is polled every
# POLL seconds (default 30). The log gets a START and an END line (with the exit code) per command.
# learning.py, peers.py, trpo_ablation.py and trpo_dynamics.py skip finished runs, so a lane that dies
# with the session is resumed by putting its lines back.
set -u
queue=${1:?usage: queue_worker.sh QUEUE_FILE}
lock="$queue.lock"
touch "$queue"
while true; do
  line=$(flock "$lock" env Q="$queue" bash -c \
    'l=$(head -n1 "$Q"); if [ -n "$l" ]; then sed -i 1d "$Q"; fi; printf "%s" "$l"')
  if [ -z "$line" ]; then sleep "${POLL:-30}"; continue; fi
  if [ "$line" = "STOP" ]; then echo "$(date -u +%FT%T) STOP"; exit 0; fi
  echo "$(date -u +%FT%T) START $line"
  bash -c "$line"
  rc=$?
  echo "$(date -u +%FT%T) END rc=$rc $line"
done
