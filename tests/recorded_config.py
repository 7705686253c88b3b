"""Does a benchmark run's recorded config equal a shipped config file? (tests of benchmarks/ tables)

A run JSON of benchmarks/learning.py keeps the config it resolved (``resolved_config``). A table that
says "the shipped configs" must be made of runs whose settings equal the config files as they stand
now; a key a run did not record is an option added after it ran, so the file must leave it at its
default (the behaviour the run had).
"""
from __future__ import annotations

import functools
import json
from pathlib import Path

from omegaconf import OmegaConf

from curiosity_rl.training.config import Config, load_config

# How a run was measured and where it wrote, not what it trained: benchmarks set these themselves.
PROTOCOL = ("seed", "output_dir", "eval", "logger", "checkpoint", "torch_threads")


def _flat(tree: dict, prefix: str = "") -> dict:
    out: dict = {}
    for key, value in tree.items():
        out.update(_flat(value, f"{prefix}{key}.") if isinstance(value, dict) else {f"{prefix}{key}": value})
    return out


@functools.lru_cache(maxsize=None)
def _settings(config: str, overrides: tuple[str, ...]) -> dict:
    tree = OmegaConf.to_container(OmegaConf.structured(load_config(config, list(overrides))))
    return {k: v for k, v in _flat(tree).items() if k.split(".")[0] not in PROTOCOL}


def mismatches(run: Path, config: Path, overrides: tuple[str, ...] = ()) -> list[str]:
    """The settings where run JSON ``run`` differs from ``config`` with ``overrides`` applied
    ("key: file value, run value"); empty when the run is that config."""
    defaults = _flat(OmegaConf.to_container(OmegaConf.structured(Config())))
    recorded = _flat(json.loads(run.read_text())["resolved_config"])
    shipped = _settings(str(config), tuple(overrides))
    return [f"{key}: {value!r}, run {recorded.get(key, defaults[key])!r}" for key, value in shipped.items()
            if value != recorded.get(key, defaults[key])]
