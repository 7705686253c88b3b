"""Every shipped config loads, validates, and says what its name promises."""
import dataclasses
from pathlib import Path

import pytest

from curiosity_rl.training.config import load_config

CONFIGS = sorted((Path(__file__).resolve().parents[1] / "configs").glob("*.yaml"))
TASKS = {"hopper": "Hopper-v5", "walker": "Walker2d-v5", "halfcheetah": "HalfCheetah-v5", "humanoid": "Humanoid-v5"}


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.stem)
def test_config_loads_and_matches_its_name(path):
    cfg = load_config(str(path), [])
    parts = path.stem.split("_")
    if parts[-1] in TASKS and "dmc" not in parts:
        assert cfg.env.name == TASKS[parts[-1]]
    if "dmc" in parts:
        assert cfg.env.backend == "dmc" and cfg.env.name == "walker-walk"
    if parts[0] == "dual":
        assert cfg.algorithm == "dual_trpo" and cfg.novelty.model == "rnd" and cfg.novelty.normalization == "reward_std"
    if parts[0] == "trpo" and len(parts) == 3 and "dmc" not in parts:
        variant = parts[1]
        assert cfg.algorithm == "trpo_exp"
        assert cfg.novelty.model == ("ae" if variant == "ae" else "rnd")
        assert cfg.novelty.normalization == ("reward_std" if variant == "nrnd" else "none")


def test_the_report_grid_is_complete():
    names = {p.stem for p in CONFIGS}
    for task in TASKS:
        assert {f"trpo_{task}", f"dual_{task}", f"trpo_ae_{task}", f"trpo_rnd_{task}", f"trpo_nrnd_{task}"} <= names
    assert {"trpo_dmc_walker", "dual_dmc_walker", "ppo_hopper", "base"} <= names


@pytest.mark.parametrize("path", sorted((CONFIGS[0].parent / "sparse").glob("*.yaml")), ids=lambda p: p.stem)
def test_sparse_configs_load(path):
    cfg = load_config(str(path), [])
    assert cfg.novelty.intrinsic_critic and cfg.novelty.normalization == "return_std"
    algorithm = {"trpo": "trpo", "trpo_rnd": "trpo_exp", "dual": "dual_trpo"}
    prefix = path.stem.rsplit("_", 1)[0]
    if prefix in algorithm:
        assert cfg.algorithm == algorithm[prefix]


def test_sparse_dual_config_is_the_reports_sync_plus_the_ess_guard_and_pis_share():
    """configs/sparse/dual_cartpole_ar4.yaml: the report's Dual TRPO (sync of actor
    and critic every 10 iterations) with only `dual.ess_min: 0.9` and `dual.target_share: 0.25`
    added; `dual.variant=report` drops both."""
    path = str(CONFIGS[0].parent / "sparse" / "dual_cartpole_ar4.yaml")
    shipped, report = load_config(path, []), load_config(path, ["dual.variant=report"])
    assert shipped.dual.ess_min == 0.9 and report.dual.ess_min is None
    assert shipped.dual.target_share == 0.25 and report.dual.target_share == 0
    assert dataclasses.replace(shipped.dual, ess_min=None, target_share=0.0, variant="report") == report.dual
    assert dataclasses.replace(shipped, dual=report.dual) == report


@pytest.mark.parametrize("task, algorithm", [("pendulum", "trpo"), ("pendulum", "dual"), ("acrobot", "trpo"),
                                             ("acrobot", "trpo_rnd"), ("acrobot", "dual")])
def test_stretch_configs_are_the_cartpole_ones_with_the_task_swapped(task, algorithm):
    """configs/sparse/*_{pendulum,acrobot}_ar4.yaml (the sparse benchmarks' stretch tasks): every setting of
    the shipped cartpole-swingup_sparse config but the task's name."""
    sparse = CONFIGS[0].parent / "sparse"
    stretch = load_config(str(sparse / f"{algorithm}_{task}_ar4.yaml"), [])
    cartpole = load_config(str(sparse / f"{algorithm}_cartpole_ar4.yaml"), [])
    name = {"pendulum": "pendulum-swingup", "acrobot": "acrobot-swingup_sparse"}[task]
    assert stretch.env.backend == "dmc" and stretch.env.name == name
    swapped = dataclasses.replace(stretch, env=dataclasses.replace(stretch.env, name=cartpole.env.name),
                                  output_dir=cartpole.output_dir)  # the default run directory names the task
    assert swapped == cartpole


def test_only_halfcheetahs_and_ants_configs_start_from_the_smaller_std():
    """The per-task setting of configs/{trpo,dual}_halfcheetah.yaml and configs/trpo_ant.yaml
    (BENCHMARKS.md, "TRPO against sb3-contrib"): initial std 0.61 there, base.yaml's 1 everywhere
    else (it costs Hopper-v5 at 100k)."""
    base = load_config(str(CONFIGS[0].parent / "base.yaml"), [])
    assert base.model.init_log_std == 0.0
    for path in CONFIGS:
        expected = -0.5 if path.stem in {"trpo_halfcheetah", "dual_halfcheetah", "trpo_ant"} else 0.0
        assert load_config(str(path), []).model.init_log_std == expected, path.stem
    # apart from the std, the two HalfCheetah configs are their family's base with the task swapped
    for algorithm, family in (("trpo", "base.yaml"), ("dual", "dual_base.yaml")):
        cheetah = load_config(str(CONFIGS[0].parent / f"{algorithm}_halfcheetah.yaml"), ["model.init_log_std=0.0"])
        generic = load_config(str(CONFIGS[0].parent / family), ["env.name=HalfCheetah-v5"])
        assert cheetah == generic, algorithm
    ant = load_config(str(CONFIGS[0].parent / "trpo_ant.yaml"), ["model.init_log_std=0.0"])
    assert ant == load_config(str(CONFIGS[0].parent / "base.yaml"), ["env.name=Ant-v5"])



@pytest.mark.parametrize("task", ["hopper", "walker", "halfcheetah", "humanoid"])
def test_each_dense_dual_config_stands_on_its_tasks_trpo_config(task):
    """configs/dual_<task>.yaml = configs/trpo_<task>.yaml with what dual_base.yaml changes of base.yaml
    (the algorithm, the novelty model, the sync): every per-task TRPO setting reaches Dual TRPO too."""
    from curiosity_rl.training.config import config_to_dict, flatten_keys

    folder = CONFIGS[0].parent
    flat = {name: flatten_keys(config_to_dict(load_config(str(folder / f"{name}.yaml"), [])))
            for name in ("base", "dual_base", f"trpo_{task}", f"dual_{task}")}
    dual_keys = {k: v for k, v in flat["dual_base"].items() if v != flat["base"].get(k) and k != "output_dir"}
    expected = {**flat[f"trpo_{task}"], **dual_keys}
    got = flat[f"dual_{task}"]
    differ = {k: (got.get(k), expected.get(k)) for k in set(got) | set(expected)
              if k != "output_dir" and got.get(k) != expected.get(k)}
    assert not differ, differ
