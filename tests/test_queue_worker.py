"""benchmarks/queue_worker.sh and sync_results.sh: the lanes that run long benchmark campaigns."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_a_lane_runs_its_queue_in_order_and_stops_at_stop(tmp_path):
    queue, out = tmp_path / "q.txt", tmp_path / "out.txt"
    queue.write_text(f"echo one >> {out}\nfalse\necho two >> {out}\nSTOP\necho never >> {out}\n")
    log = subprocess.run(["bash", str(ROOT / "benchmarks" / "queue_worker.sh"), str(queue)], capture_output=True,
                         text=True, timeout=30, env={**os.environ, "POLL": "0.1"}).stdout
    assert out.read_text() == "one\ntwo\n"
    assert queue.read_text() == f"echo never >> {out}\n"  # started lines and STOP are removed, the rest stay
    assert "END rc=1 false" in log and log.count("START") == 3 and log.rstrip().endswith("STOP")


def test_sync_copies_only_new_or_later_changed_result_jsons(tmp_path):
    src, dst = tmp_path / "src" / "benchmarks" / "results", tmp_path / "dst" / "benchmarks" / "results"
    (src / "peers" / "1M").mkdir(parents=True)
    (dst / "peers" / "1M").mkdir(parents=True)
    (src / "peers" / "1M" / "new.json").write_text("{}")
    (src / "same.json").write_text("[1]")
    (dst / "same.json").write_text("[1]")
    (src / "changed.json").write_text("[2]")
    (dst / "changed.json").write_text("[1]")
    (src / "table.md").write_text("not a result")
    (src / "stale.json").write_text("[old]")  # main regenerated it after the worktree's copy: kept
    (dst / "stale.json").write_text("[new]")
    os.utime(src / "stale.json", (1_000_000, 1_000_000))
    os.utime(src / "changed.json", (4_000_000_000, 4_000_000_000))
    log = subprocess.run(["bash", str(ROOT / "benchmarks" / "sync_results.sh"), str(tmp_path / "src"),
                          str(tmp_path / "dst")], capture_output=True, text=True, check=True).stdout
    assert log.split() == ["synced", "changed.json", "synced", "peers/1M/new.json"]
    assert (dst / "changed.json").read_text() == "[2]" and (dst / "peers" / "1M" / "new.json").exists()
    assert not (dst / "table.md").exists() and (dst / "stale.json").read_text() == "[new]"
