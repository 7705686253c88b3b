#!/usr/bin/env bash
# Copies the result JSONs under SRC/benchmarks/results that DST/benchmarks/results lacks, or that differ
# and were written later than DST's copy, into DST (e.g. from a worktree the lanes run in, so that main's
# checkout stays free for work), and names each. A file DST rewrote since (a regenerated table's JSON) stays.
#
#   bash benchmarks/sync_results.sh /work/wt_lanes /work/main
set -eu
src="${1:?usage: sync_results.sh SRC_REPO DST_REPO}/benchmarks/results"
dst="${2:?usage: sync_results.sh SRC_REPO DST_REPO}/benchmarks/results"
cd "$src"
find . -name '*.json' | sort | while read -r f; do
  if [ ! -e "$dst/$f" ] || { [ "$f" -nt "$dst/$f" ] && ! cmp -s "$f" "$dst/$f"; }; then
    mkdir -p "$dst/$(dirname "$f")"
    cp "$f" "$dst/$f"
    echo "synced ${f#./}"
  fi
done
