"""benchmarks/sparse_reach.py: the counts it reports, on exact trajectories and on the real task."""
import json

import numpy as np

from benchmarks import sparse_reach


def test_summarize_counts_prefixes_exactly():
    # two episodes: one passes x = 5 at steps 3 and 4 (of 0-based 0..4), one never
    xs = [np.array([0.0, 2.0, 4.0, 6.0, 7.0]), np.array([0.0, -1.0, 1.0, 2.0, 3.0])]
    out = sparse_reach.summarize(xs, horizons=[3, 5], thresholds=[5.0, 6.5])
    assert out["3"]["thresholds"]["5"] == {"share_rewarded": 0.0, "mean_return": 0.0, "episodes_rewarded": 0}
    assert out["5"]["thresholds"]["5"] == {"share_rewarded": 0.5, "mean_return": 1.0, "episodes_rewarded": 1}
    assert out["5"]["thresholds"]["6.5"]["mean_return"] == 0.5
    assert out["5"]["furthest_x"]["q100"] == 7.0
    assert out["3"]["furthest_x"]["q100"] == 4.0


def test_terminated_episode_counts_its_own_steps():
    out = sparse_reach.summarize([np.array([6.0, 6.0])], horizons=[100], thresholds=[5.0])
    assert out["100"]["thresholds"]["5"]["mean_return"] == 2.0


def test_main_on_the_real_task(tmp_path):
    (rec,) = sparse_reach.main(["--episodes", "2", "--horizons", "10", "20", "--thresholds", "0.1",
                                "--out", str(tmp_path)])
    assert rec["dt"] == 0.05 and rec["machine"]["cpu_model"]
    written = json.loads(next(tmp_path.glob("sparse_reach_SparseHalfCheetah-v5_*.json")).read_text())
    assert written["table"] == rec["table"]
    for rule in sparse_reach.RULES:
        for h in ("10", "20"):
            cell = rec["results"][rule][h]["thresholds"]["0.1"]
            assert 0 <= cell["mean_return"] <= int(h)
        # a longer prefix of the same episodes reaches at least as far
        assert rec["results"][rule]["20"]["furthest_x"]["q100"] >= rec["results"][rule]["10"]["furthest_x"]["q100"]
