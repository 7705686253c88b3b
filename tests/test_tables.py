"""benchmarks/tables.py: every committed generated table, figure's data and document block is what the raw
JSON gives now (``python -m benchmarks.tables`` rewrites them; this test only compares)."""
from __future__ import annotations

import json
import re

import numpy as np

from benchmarks import tables


def test_committed_tables_figures_and_blocks_match_the_raw_json():
    differs = tables.run(check=True)
    assert not differs, "stale (run `python -m benchmarks.tables`): " + ", ".join(dict.fromkeys(differs))


def test_every_figure_has_its_data_beside_it():
    for png, data, _ in tables.figures():
        assert png.exists(), png
        assert json.loads(png.with_suffix(".json").read_text()) == json.loads(json.dumps(data))


def test_documents_name_no_session_or_issue_numbers():
    for doc in tables.DOCS:
        text = (tables.ROOT / doc).read_text()
        assert not re.findall(r"\b(session|issue) #?[0-9]+", text, re.I), doc


def test_iqm_band_and_mean_ci_are_reproducible_and_bracket_the_point():
    values = np.array([[1.0, 2.0], [2.0, 4.0], [3.0, 6.0], [10.0, 20.0]])
    iqm, lo, hi = tables.iqm_band(values)
    assert np.allclose(iqm, [2.5, 5.0])  # the middle half of four runs
    assert np.all(lo <= iqm) and np.all(iqm <= hi)
    assert tables.iqm_band(values)[1].tolist() == lo.tolist()
    m, low, high = tables.mean_ci([1.0, 2.0, 3.0])
    assert m == 2.0 and low <= m <= high
    assert tables._seeds([0, 1, 2, 4, 5, 7]) == "0-2,4-5,7"


def _record(final_return: float, curve: list[float]) -> dict:
    return {"summary": {"final_eval_return_mean": final_return},
            "eval_curve": [{"frames": 25_000 * (i + 1), "eval_return": v} for i, v in enumerate(curve)]}


def test_heldout_dense_judges_the_rule_only_on_every_seed(tmp_path, monkeypatch):
    monkeypatch.setattr(tables, "LEARNING", tmp_path)
    folder = tmp_path / "held"
    folder.mkdir()
    write = lambda stem, seed, value: (folder / f"{stem}_s{seed}.json").write_text(
        json.dumps(_record(value, [value] * 5)))
    for seed, (t, d) in zip((10, 11), ((1000, 960), (1000, 940))):  # Dual 950 = TRPO - 5%: met
        write("trpo_hopper", seed, t)
        write("dual_hopper", seed, d)
    for seed, (t, d) in zip((10, 11), ((1000, 949), (1000, 949))):  # 949 < 950: not met
        write("trpo_walker", seed, t)
        write("dual_walker", seed, d)
    write("trpo_halfcheetah", 10, 500)  # one side, one seed: open
    rows = {line.split(" | ")[0].strip("| "): line for line in
            tables.heldout_dense("held", seeds=(10, 11)).splitlines()[2:]}
    assert rows["Hopper-v5"].split(" | ")[6] == "yes"
    assert rows["Walker2d-v5"].split(" | ")[6] == "**no**"
    assert rows["HalfCheetah-v5"].split(" | ")[6] == "open (0 of 2 seeds)"
    assert "960, 940" in rows["Hopper-v5"] and "-5%" in rows["Hopper-v5"]
    assert tables.heldout_dense("nothing", seeds=(10, 11)).startswith("No runs")


def test_heldout_sparse_adds_the_sb3_peer_and_counts_fisher_against_the_reference(tmp_path, monkeypatch):
    monkeypatch.setattr(tables, "LEARNING", tmp_path / "learning")
    monkeypatch.setattr(tables, "RESULTS", tmp_path)
    (tmp_path / "learning" / "held").mkdir(parents=True)
    (tmp_path / "peers" / "held").mkdir(parents=True)
    for seed in range(10, 18):
        curve = [0.0, 700.0, 650.0]
        (tmp_path / "learning" / "held" / f"dual_s{seed}.json").write_text(json.dumps(_record(650.0, curve)))
        (tmp_path / "learning" / "held" / f"trpo_s{seed}.json").write_text(
            json.dumps(_record(0.0 if seed < 16 else 700.0, [0.0, 700.0 if seed >= 16 else 0.0])))
        if seed < 12:
            (tmp_path / "peers" / "held" / f"sb3_task_s{seed}.json").write_text(json.dumps(
                {"side": "sb3", "task": "task", "seed": seed, "eval_return_mean": 10.0}))
    rows = tables.heldout_sparse("held", [("x/dual", "dual"), ("x/trpo", "trpo")], threshold=600,
                                 reference=("x/trpo", "sb3"), peer=("task", "sb3")).splitlines()[2:]
    dual, trpo, sb3 = (row.strip(" |").split(" | ") for row in rows)
    assert dual[5] == "8 of 8" and trpo[5] == "2 of 8" and dual[6] == "0"
    assert dual[4] == ", ".join(["0.05M"] * 8)  # first >= 600 at the second evaluation, 50k frames
    assert trpo[4] == ", ".join(["never"] * 6 + ["0.05M"] * 2)
    assert dual[7] == "0.003 (8/8 against 2/8)"  # one-sided Fisher exact, 8/8 vs 2/8
    assert dual[8] == "0.167 (2/2 against 0/2)"  # against sb3: only the seeds both have
    assert sb3[1:7] == ["2", "10, 10", "—", "—", "0 of 2", "—"] and sb3[8] == "—"
