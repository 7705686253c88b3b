"""benchmarks/dual_final.py: the dense goal table and aggregate on hand-made run records."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
from benchmarks import common, dual_final  # noqa: E402
from recorded_config import mismatches  # noqa: E402

TASKS = dual_final.TASKS


def record(final: float, curve: list[float]) -> dict:
    return {"summary": {"final_eval_return_mean": final}, "eval_curve": [{"eval_return": v} for v in curve]}


def write(folder: Path, stem: str, seed: int, final: float, curve: list[float]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{stem}_s{seed}.json").write_text(json.dumps(record(final, curve)))


def test_goal_table_ratios_last5_and_one_aggregate_per_variant(tmp_path, monkeypatch):
    monkeypatch.setattr(dual_final, "LEARNING", tmp_path)
    base, screen = tmp_path / "final", tmp_path / "screen"
    for task in TASKS:
        for seed in (0, 1, 2):
            write(base, f"trpo_{task}", seed, 100.0 + seed, [90.0] * 5 + [100.0] * 5)
            write(base, f"dual_{task}", seed, 96.0 + seed, [100.0] * 10)  # -4%: within the goal's 5%
            write(screen, f"dual_{task}_bound", seed, 50.0, [50.0] * 6)
    write(base, "trpo_hopper", 3, 500.0, [500.0] * 5)  # a seed Dual has not run: left out
    text, result = dual_final.build("final", reps=200, screen_tag="screen")
    hopper = result["tasks"]["hopper"]
    assert hopper["seeds"] == [0, 1, 2] and hopper["trpo"] == [100.0, 101.0, 102.0]
    assert hopper["ratio"] == pytest.approx(97 / 101 - 1) and hopper["goal_met"]
    assert hopper["trpo_last5"] == [100.0] * 3 and hopper["ratio_last5"] == pytest.approx(0.0)
    bound = result["screens"]["hopper_bound"]
    assert bound["ratio"] == pytest.approx(50 / 101 - 1) and not bound["goal_met"]
    # aggregates: scores divided by TRPO's mean on the same seeds, so TRPO's IQM is ~1
    assert result["aggregate"]["seeds"] == [0, 1, 2]
    assert result["aggregate"]["trpo"][0] == pytest.approx(1.0, abs=0.01)
    assert result["aggregate"]["dual"][0] == pytest.approx(97 / 101, abs=0.01)
    assert result["aggregate_screens"]["bound"]["dual"][0] == pytest.approx(50 / 101)
    assert "| hopper: bound | 0,1,2 |" in text and "Dual TRPO bound 0.50" in text


def test_a_stem_never_picks_up_a_screened_mechanism_that_starts_with_s(tmp_path):
    write(tmp_path, "dual_hopper", 0, 1.0, [1.0])
    write(tmp_path, "dual_hopper_synckl", 0, 2.0, [2.0])
    assert common.load_runs(tmp_path, "dual_hopper")[0]["summary"]["final_eval_return_mean"] == 1.0
    assert common.load_runs(tmp_path, "dual_hopper_synckl")[0]["summary"]["final_eval_return_mean"] == 2.0


def test_bootstrap_cis_are_reproducible_and_leave_numpy_global_rng_alone():
    """rliable 1.2 resamples with np.random.choice, ignoring random_state: the CI must not
    depend on, nor move, the caller's global numpy state."""
    import numpy as np

    scores = np.random.RandomState(1).rand(5, 4)
    np.random.seed(123)
    before = np.random.get_state()[1].copy()
    first = dual_final.iqm_ci(scores, reps=500)
    assert (np.random.get_state()[1] == before).all()
    np.random.rand(7)  # another global state: the same CI
    assert dual_final.iqm_ci(scores, reps=500) == first


def test_named_sources_take_each_tasks_rows_from_its_own_tag_and_stem(tmp_path, monkeypatch):
    """--shipped: a task's TRPO and Dual runs may live under other tags and stems than --tag's."""
    monkeypatch.setattr(dual_final, "LEARNING", tmp_path)
    for seed in (0, 1):
        write(tmp_path / "old", "trpo_hopper", seed, 100.0, [100.0] * 5)
        write(tmp_path / "old", "dual_hopper", seed, 10.0, [10.0] * 5)  # not the shipped Dual: ignored
        write(tmp_path / "screen", "dual_hopper_synckl", seed, 110.0, [110.0] * 5)
        write(tmp_path / "rerun", "trpo_walker", seed, 200.0, [200.0] * 5)
        write(tmp_path / "rerun", "dual_walker", seed, 180.0 + seed, [180.0] * 5)
    write(tmp_path / "old", "trpo_walker", 0, 9999.0, [9999.0] * 5)  # superseded by the rerun: ignored
    sources = {"hopper": (("old", "trpo_hopper"), ("screen", "dual_hopper_synckl")),
               "walker": (("rerun", "trpo_walker"), ("rerun", "dual_walker"))}
    text, result = dual_final.build("old", reps=200, sources=sources)
    assert result["tasks"]["hopper"]["dual"] == [110.0, 110.0]
    assert result["tasks"]["hopper"]["ratio"] == pytest.approx(0.10)
    assert result["tasks"]["walker"]["trpo"] == [200.0, 200.0]
    assert result["tasks"]["walker"]["ratio"] == pytest.approx(180.5 / 200 - 1) and not result["tasks"]["walker"]["goal_met"]
    assert result["aggregate"]["tasks"] == ["hopper", "walker"] and result["aggregate"]["seeds"] == [0, 1]
    assert "hopper TRPO old/trpo_hopper, Dual screen/dual_hopper_synckl" in text
    assert result["sources"]["walker"] == [["rerun", "trpo_walker"], ["rerun", "dual_walker"]]


def test_shipped_sources_name_each_task_once_and_existing_configs():
    assert set(dual_final.SHIPPED) == set(TASKS)
    for task, ((_, trpo_stem), (_, dual_stem)) in dual_final.SHIPPED.items():
        assert trpo_stem == f"trpo_{task}" and dual_stem.startswith(f"dual_{task}")
        assert (ROOT / "configs" / f"{trpo_stem}.yaml").exists() and (ROOT / "configs" / f"dual_{task}.yaml").exists()


def test_a_candidate_is_judged_against_the_trpo_runs_of_its_screen_on_the_tasks_it_has(tmp_path, monkeypatch):
    monkeypatch.setattr(dual_final, "LEARNING", tmp_path)
    monkeypatch.setitem(dual_final.CANDIDATES, "c", {"hopper": ("cand", "dual_hopper"), "walker": ("grid", "dual_walker")})
    for seed in (0, 1):
        write(tmp_path / "1M_final", "trpo_hopper", seed, 100.0, [100.0] * 5)
        write(tmp_path / "cand", "dual_hopper", seed, 97.0, [97.0] * 5)
    sources = dual_final.candidate_sources("c")
    assert sources["hopper"] == (dual_final.CANDIDATE_TRPO["hopper"], ("cand", "dual_hopper"))
    text, result = dual_final.build("unused", reps=200, sources=sources)
    assert list(result["tasks"]) == ["hopper"]  # walker's candidate runs are not there yet
    assert result["tasks"]["hopper"]["ratio"] == pytest.approx(-0.03) and result["tasks"]["hopper"]["goal_met"]
    with pytest.raises(SystemExit):
        dual_final.main(["--shipped", "--candidate", "c"])


def test_every_candidate_names_tasks_of_the_benchmark_and_their_shipped_config():
    for name, runs in dual_final.CANDIDATES.items():  # a screen may name one task first
        assert runs and set(runs) <= set(TASKS), name
        # a candidate's runs are its task's shipped config, or a screened one of SCREENED
        assert all(stem == f"dual_{task}" or stem in SCREENED for task, (_, stem) in runs.items()), name
        assert all(stem.startswith(f"dual_{task}") for task, (_, stem) in runs.items()), name


# The candidate runs made from a screen config (a run's JSON records what it resolved): stem ->
# (the task config, the overrides that make it). decay's Hopper runs ran on dual_hopper.yaml with
# base.yaml's critic fit (the file now ships Hopper's own).
SCREENED = {"dual_hopper_decay": ("dual_hopper", ("value.epochs=5", "value.minibatch_size=64",
                                                  "novelty.beta_decay_frames=500000"))}


def test_each_screened_candidate_run_recorded_its_screen_settings():
    """A candidate's runs of a screened config (SCREENED) were made with the task config as it stands now
    and the screen's overrides, up to the evaluation protocol (recorded_config.py)."""
    checked = 0
    for runs in dual_final.CANDIDATES.values():
        for task, (tag, stem) in runs.items():
            if stem == f"dual_{task}":
                continue
            config, overrides = SCREENED[stem]
            paths = sorted((ROOT / "benchmarks" / "results" / "learning" / tag).glob(f"{stem}_s*.json"))
            assert paths, (tag, stem)
            for path in paths:
                assert mismatches(path, ROOT / "configs" / f"{config}.yaml", overrides) == [], path
                checked += 1
    assert checked >= 5  # decay's five Hopper seeds


def test_each_shipped_run_recorded_the_config_a_user_gets_today():
    """Every run SHIPPED names (TRPO's and Dual's, every seed in benchmarks/results/) was made with the
    settings of configs/{trpo,dual}_<task>.yaml as they stand now, up to the evaluation protocol
    (recorded_config.py), or, for the runs SHIPPED_BEFORE names, with exactly the settings it says."""
    for task, runs in dual_final.SHIPPED.items():
        for (tag, stem), side in zip(runs, ("trpo", "dual")):
            before_side, overrides = dual_final.SHIPPED_BEFORE.get(task, (None, ()))
            overrides = overrides if before_side == side else ()
            paths = sorted((ROOT / "benchmarks" / "results" / "learning" / tag).glob(f"{stem}_s*.json"))
            assert paths, (tag, stem)
            for path in paths:
                assert mismatches(path, ROOT / "configs" / f"{side}_{task}.yaml", overrides) == [], path


def test_shipped_before_names_a_real_difference():
    """SHIPPED_BEFORE's runs do differ from today's file (else the entry is stale)."""
    for task, (side, _) in dual_final.SHIPPED_BEFORE.items():
        tag, stem = dual_final.SHIPPED[task][("trpo", "dual").index(side)]
        path = sorted((ROOT / "benchmarks" / "results" / "learning" / tag).glob(f"{stem}_s*.json"))[0]
        assert mismatches(path, ROOT / "configs" / f"{side}_{task}.yaml") != []
