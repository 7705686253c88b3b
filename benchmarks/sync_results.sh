#!/usr/bin/env bash
# Copies the result JSONs that are new or changed under SRC/benchmarks/results into DST/benchmarks/results
# (e.g. from a worktree the lanes run in, so that main's checkout stays free for work), and names each.
#
#   bash benchmarks/sync_results.sh /work/wt_lanes /work/main
set -eu
src="${1:?usage: sync_results.sh SRC_REPO DST_REPO}/benchmarks/results"
dst="${2:?usage: sync_results.sh SRC_REPO DST_REPO}/benchmarks/results"
cd "$src"
find . -name '*.json' | sort | while read -r f; do
  if ! cmp -s "$f" "$dst/$f"; then
    mkdir -p "$dst/$(dirname "$f")"
    cp "$f" "$dst/$f"
    echo "synced ${f#./}"
  fi
done
