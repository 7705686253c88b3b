"""Typed, validated run configuration, on OmegaConf structured configs.

A run is described by one :class:`Config`: a tree of dataclasses (the OmegaConf schema) whose
fields each carry a one-line help string and, where relevant, the allowed choices or range
(:func:`curiosity_rl.config_fields.option`). The shared groups (``env``, ``collector``,
``model``, ``value``, ``eval``, ...) are :class:`RunConfig`'s, defined here; each algorithm's
groups (``trpo``, ``ppo``, ``novelty``, ``dual``) live in its package and come in through the
algorithm registry (:mod:`curiosity_rl.algorithms.registry`), so :class:`Config` is
:func:`config_class`, rebuilt when an algorithm is registered. A group may carry its own
cross-field ``check(cfg)`` and a ``PRESETS`` table for its ``variant`` key. Defaults follow
OpenAI Baselines' TRPO (``trpo_mpi``) as used by the report. What the rest of the library gets
is a plain :class:`Config` dataclass instance (``OmegaConf.to_object``).

A configuration is built from, in order of increasing priority:

1. the dataclass defaults (``OmegaConf.structured``);
2. a YAML file (``OmegaConf.load``), which may name a parent with ``base: other.yaml``
   (resolved relative to the file that names it, merged with ``OmegaConf.merge``, the child
   winning, chains allowed, cycles rejected);
3. dotted command-line overrides ``key.sub=value`` (``merge_with_dotlist``; the value is
   YAML, read by OmegaConf's loader, so ``value.lr=1e-4`` is a float).

Everything is checked before anything runs: OmegaConf rejects unknown keys and values that do
not convert to the field's type; on top of that a bool or str field takes only a bool or str
(OmegaConf would turn ``1`` into ``True`` and ``5`` into ``'5'``), an int field takes an
integral float (``collector.total_frames=1e6``), and the range, choice and cross-field checks
and that the environment exists are ours. Every problem is a :class:`ConfigError` whose
message is one line naming the offending dotted key or file (OmegaConf's multi-line errors are
rewritten from their ``full_key``). Nothing here creates files or directories, except
:func:`save_config` writing the file it is asked to write.

Every registered group stays in every run's config, whichever the algorithm: the groups are
shared (``value``, ``trpo`` and ``novelty`` serve several algorithms), a full record keeps a run's
``config.yaml``, its checkpoint and ``benchmarks/results`` ``resolved_config`` readable by one
schema, and resume / sweep / report compare saved and new configs key by key, which a config
without the unused groups would make depend on the library version that wrote it.

Length: the shared schema with its help strings is ~120 lines of this file; of the rest, OmegaConf does
the YAML, merging, dotted overrides and unknown keys, and what remains is what it does not: the
strict leaf types above, rewriting its errors into one line, ranges and choices, the env-name
checks with did-you-mean hints, ``--help`` and the resume rules.

Old configs: the removed top-level ``device`` key (it was validated, never applied; everything
runs on the CPU) is dropped when it is ``cpu`` and an error otherwise; ``logger.backend: csv``
is read as its new name ``none``; a key of :data:`REMOVED_KEYS` (a screened-out mechanism) is
dropped when it holds the value that switched the mechanism off, and is an error naming the
commit where its code last lived otherwise.

Examples:
    >>> cfg = load_config(None, ["trpo.max_kl=0.02", "env.name=walker-walk", "env.backend=dmc"])
    >>> cfg.trpo.max_kl, cfg.env.name, cfg.output_dir
    (0.02, 'walker-walk', 'runs/trpo_walker-walk_s0')
    >>> load_config(None, ["trpo.max_kll=0.02"])
    Traceback (most recent call last):
    ...
    curiosity_rl.errors.ConfigError: unknown key 'trpo.max_kll' (did you mean 'trpo.max_kl'?)
    >>> config_from_dict(config_to_dict(cfg)) == cfg
    True
"""
from __future__ import annotations

import argparse
import copy
import dataclasses
import difflib
import io
import math
import os
import re
import sys
import types
import typing
from dataclasses import dataclass, field
from typing import Any

import yaml
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import ConfigKeyError, OmegaConfBaseException, ValidationError

from curiosity_rl.errors import ConfigError
from curiosity_rl.config_fields import option

__all__ = [
    "ConfigError", "Config", "RunConfig", "config_class", "EnvConfig", "CollectorConfig", "ModelConfig",
    "ValueConfig", "EvalConfig", "CheckpointConfig", "LoggerConfig", "TrainConfig", "REMOVED_KEYS", "load_config",
    "config_from_dict", "config_to_dict", "flatten_keys", "save_config", "default_output_dir",
    "help_text", "parse_args", "RESUME_OVERRIDABLE",
]


_f = option



# --------------------------------------------------------------------------- groups
@dataclass
class EnvConfig:
    """Environment: which task, how many copies, observation preprocessing."""

    backend: str = _f("gym", "simulator: 'gym' (gymnasium id) or 'dmc' (dm-control suite)",
                      choices=("gym", "dmc"))
    name: str = _f("Hopper-v5", "gymnasium id (e.g. Hopper-v5, or SparseHalfCheetah-v5: a MuJoCo locomotion "
                   "task paying 1 per step while the torso's x > 5, curiosity_rl.envs.sparse), or 'domain-task' "
                   "for dm-control (e.g. walker-walk, cartpole-swingup_sparse; split on the first '-')")
    num_envs: int = _f(1, "number of environment copies stepped together (see env.vectorization)", ge=1)
    vectorization: str = _f("auto", "how copies are stepped when num_envs > 1: 'gym_sync' (one in-process "
                            "gymnasium SyncVectorEnv; dm-control tasks through a flat-observation adapter), "
                            "'gym_async' (the same copies in a gymnasium AsyncVectorEnv, a worker process each), "
                            "'serial' (TorchRL SerialEnv), or 'auto' (= gym_sync)",
                            choices=("auto", "serial", "gym_sync", "gym_async"))
    normalize_obs: bool = _f(True, "normalise observations with running mean/std (clipped to +-10)")
    normalize_reward: bool = _f(False, "scale training rewards by the running std of the discounted return "
                                "(gamma = value.gamma; Engstrom et al. 2020's reward scaling, no mean subtracted, "
                                "clipped to +-10). Logged train/eval returns stay raw. With a novelty bonus "
                                "(trpo_exp, dual_trpo) beta then weighs r_int against the scaled reward")
    max_episode_steps: int | None = _f(None, "episode step limit; null = the task's own limit "
                                       "(gymnasium TimeLimit, dm-control 1000 steps); counts simulator steps", ge=1)
    sparse_threshold: float | None = _f(None, "a Sparse<Task>-v5 task's x, in metres, that the torso must be past for "
                                        "a step to pay 1 (curiosity_rl.envs.sparse); null = VIME's 5. Only for "
                                        "those tasks", gt=0)
    action_repeat: int = _f(1, "apply each policy action for this many simulator steps, summing the rewards "
                            "(dm-control's action repeat). collector.* and eval.every_frames count simulator "
                            "frames, as TorchRL's frame_skip does; the collector gets 1/action_repeat of them "
                            "as policy steps, and value.gamma discounts per policy step", ge=1)


@dataclass
class CollectorConfig:
    """Data collection budget."""

    total_frames: int = _f(1_000_000, "total environment steps (summed over envs) of the run", ge=1)
    frames_per_batch: int = _f(1024, "environment steps per policy iteration (summed over envs)", ge=1)
    engine: str = _f("auto", "what steps the env: 'vector' (curiosity_rl.collectors.VectorCollector, "
                     "the in-process gym_sync vector env on plain tensors), 'torchrl' (torchrl.collectors.Collector), "
                     "'auto' (vector where it can run the env, else torchrl); the two give equal batches",
                     choices=("auto", "vector", "torchrl"))


@dataclass
class ModelConfig:
    """Policy and value networks (separate MLPs, Gaussian policy with state-independent std)."""

    hidden_sizes: list[int] = _f([64, 64], "hidden layer widths of the policy and value MLPs", ge=1)
    activation: str = _f("tanh", "hidden activation", choices=("tanh", "relu", "elu"))
    init_log_std: float = _f(0.0, "initial log standard deviation of the Gaussian policy")


@dataclass
class ValueConfig:
    """Value function and advantage estimation (GAE)."""

    gamma: float = _f(0.99, "discount factor, in (0, 1]", gt=0, le=1)
    lmbda: float = _f(0.95, "GAE lambda, in (0, 1] (0.95, not trpo_mpi's 0.98: configs/base.yaml says why)", gt=0, le=1)
    lr: float = _f(1e-3, "Adam learning rate of the value network", gt=0)
    epochs: int = _f(5, "value-regression epochs per iteration", ge=1)
    minibatch_size: int = _f(64, "value-regression minibatch size", ge=1)
    loss_type: str = _f("l2", "value regression loss", choices=("l1", "l2", "smooth_l1"))


@dataclass
class EvalConfig:
    """Deterministic evaluation on a separate environment."""

    episodes: int = _f(5, "episodes per evaluation (>= 1)", ge=1)
    every_frames: int = _f(50_000, "evaluate every this many collected frames (>= 1)", ge=1)
    final_episodes: int | None = _f(None, "episodes of the final evaluation (summary.json); null = eval.episodes",
                                    ge=1)
    final_sampled: bool = _f(True, "after the final deterministic evaluation, run as many episodes with "
                             "sampled actions (summary.json final_sampled_*): a brittle mean action shows as "
                             "a gap between the two")
    average_decay: float | None = _f(None, "also evaluate an exponential moving average of the evaluated policy's "
                                     "parameters, theta_avg <- decay*theta_avg + (1-decay)*theta after every update "
                                     "(weight averaging, Nikishin et al. 2018), on the same episodes' starting "
                                     "states: eval_return_avg in metrics.csv, final_avg_* in summary.json; training "
                                     "never reads it; null = off", ge=0, lt=1)


@dataclass
class CheckpointConfig:
    """Checkpointing for resume."""

    every_iterations: int = _f(10, "save a checkpoint every this many iterations (>= 1)", ge=1)


@dataclass
class LoggerConfig:
    """Metrics logging."""

    backend: str = _f("none", "where metrics rows go besides metrics.csv (always written): 'none' = "
                      "nowhere else ('csv', its old name, is read as 'none'), 'tensorboard' "
                      "(RUN_DIR/tensorboard), 'wandb' (offline, RUN_DIR/wandb)",
                      choices=("none", "tensorboard", "wandb"))
    progress_bar: bool = _f(True, "show a tqdm progress bar")
    video_every_frames: int | None = _f(None, "record one deterministic episode as RUN_DIR/videos/"
                                        "frames_<F>.mp4 every this many frames and at the end "
                                        "(needs MUJOCO_GL=egl headless); null = no videos", ge=1)
    wandb_project: str = _f("curiosity_rl", "W&B project name (backend 'wandb', offline mode)")


@dataclass
class TrainConfig:
    """What the training loop does with bad data (curiosity_rl.algorithms.nonfinite)."""

    nonfinite: str = _f("skip", "transitions with a NaN / inf observation, reward or action: 'skip' = left out "
                        "of every loss and statistic (counted in metrics.csv nonfinite_frames, warned once), "
                        "'raise' = stop the run with a one-line error (exit code 1)", choices=("skip", "raise"))


@dataclass
class RunConfig:
    """The groups every run has, whatever its algorithm; :func:`config_class` adds the
    registered algorithms' groups (``trpo``, ``ppo``, ``novelty``, ``dual``, ...)."""

    algorithm: str = _f("trpo", "algorithm to train (a name registered in curiosity_rl.algorithms)")
    seed: int = _f(0, "random seed (torch, environments)", ge=0)
    output_dir: str = _f("", "run directory; empty = runs/{algorithm}_{env.name}_s{seed}")
    torch_threads: int = _f(1, "torch.set_num_threads value", ge=1)
    env: EnvConfig = field(default_factory=EnvConfig, metadata={"help": EnvConfig.__doc__})
    collector: CollectorConfig = field(default_factory=CollectorConfig,
                                       metadata={"help": CollectorConfig.__doc__})
    model: ModelConfig = field(default_factory=ModelConfig, metadata={"help": ModelConfig.__doc__})
    value: ValueConfig = field(default_factory=ValueConfig, metadata={"help": ValueConfig.__doc__})
    eval: EvalConfig = field(default_factory=EvalConfig, metadata={"help": EvalConfig.__doc__})
    checkpoint: CheckpointConfig = field(default_factory=CheckpointConfig,
                                         metadata={"help": CheckpointConfig.__doc__})
    logger: LoggerConfig = field(default_factory=LoggerConfig, metadata={"help": LoggerConfig.__doc__})
    train: TrainConfig = field(default_factory=TrainConfig, metadata={"help": TrainConfig.__doc__})


#: Keys that may change when resuming a run: dotted leaves, or group prefixes ending in '.'.
RESUME_OVERRIDABLE: tuple[str, ...] = ("collector.total_frames", "eval.", "logger.", "train.nonfinite")

_BASE_KEY = "base"


class _Schema(typing.NamedTuple):
    cls: type  # the Config dataclass: RunConfig plus every registered algorithm's groups
    groups: dict  # group name -> its dataclasses.Field
    leaves: dict  # dotted key -> (dataclasses.Field, type)


_SCHEMA: dict[int, _Schema] = {}


def _schema() -> _Schema:
    """The schema of the registered algorithms (rebuilt when one is registered)."""
    from curiosity_rl.algorithms import registry

    version = registry.version()
    if version not in _SCHEMA:
        fields = [("algorithm", str, _f("trpo", RunConfig.__dataclass_fields__["algorithm"].metadata["help"],
                                        choices=tuple(registry.names())))]
        fields += [(name, cls, field(default_factory=cls, metadata={"help": cls.__doc__}))
                   for name, cls in registry.config_groups().items()]
        cls = dataclasses.make_dataclass("Config", fields, bases=(RunConfig,))
        cls.__module__, cls.__doc__ = __name__, "Complete configuration of one training run."
        groups = {f.name: f for f in dataclasses.fields(cls) if dataclasses.is_dataclass(f.default_factory)}
        _SCHEMA.clear()
        _SCHEMA[version] = _Schema(cls, groups, {key: (f, tp) for key, f, tp in _leaves(cls)})
    return _SCHEMA[version]


def config_class() -> type:
    """The :class:`Config` dataclass: :class:`RunConfig` plus the registered algorithms' groups."""
    return _schema().cls


if typing.TYPE_CHECKING:  # for annotations; at run time ``Config`` is config_class()
    Config = RunConfig


def __getattr__(name: str) -> Any:  # ``Config`` follows the registry
    if name == "Config":
        return config_class()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# --------------------------------------------------------------------------- schema helpers
def _unwrap_optional(tp: Any) -> tuple[Any, bool]:
    args = typing.get_args(tp)
    if typing.get_origin(tp) in (typing.Union, types.UnionType) and len(args) == 2 and type(None) in args:
        return next(a for a in args if a is not type(None)), True
    return tp, False


def _type_name(tp: Any) -> str:
    base, optional = _unwrap_optional(tp)
    name = f"list[{typing.get_args(base)[0].__name__}]" if typing.get_origin(base) is list else base.__name__
    return f"{name} | None" if optional else name


def _leaves(cls: type | None = None, prefix: str = "") -> list[tuple[str, dataclasses.Field, Any]]:
    """All (dotted key, field, type) leaves of a config dataclass (default: the whole
    :class:`Config`), in declaration order."""
    cls = config_class() if cls is None else cls
    hints, out = typing.get_type_hints(cls), []
    for f in dataclasses.fields(cls):
        if dataclasses.is_dataclass(hints[f.name]):
            out += _leaves(hints[f.name], f"{prefix}{f.name}.")
        else:
            out.append((prefix + f.name, f, hints[f.name]))
    return out


def _suggest(key: str) -> str:
    keys = [*_schema().leaves, *_schema().groups]
    match = difflib.get_close_matches(key, keys, n=1, cutoff=0.6)
    if not match:  # a typo in the last component only: compare against siblings
        head, _, tail = key.rpartition(".")
        near = difflib.get_close_matches(tail, [k.rpartition(".")[2] for k in keys if k.rpartition(".")[0] == head],
                                         n=1, cutoff=0.6)
        match = [f"{head}.{near[0]}" if head else near[0]] if near else []
    return f" (did you mean '{match[0]}'?)" if match else ""


def _short(value: Any) -> str:
    r = repr(value)
    return r if len(r) <= 60 else r[:57] + "..."


def _got(value: Any) -> str:
    return "got None" if value is None else f"got {type(value).__name__} {_short(value)}"


# --------------------------------------------------------------------------- YAML, base chains, overrides
def _read_yaml_file(path: str) -> DictConfig:
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except FileNotFoundError:
        raise ConfigError(f"{path}: config file not found") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a directory, not a config file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: cannot read config file ({type(exc).__name__}: {exc})") from None
    try:
        conf = OmegaConf.load(io.StringIO(text))
    except yaml.YAMLError as exc:
        mark, problem = getattr(exc, "problem_mark", None), getattr(exc, "problem", None) or str(exc)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ConfigError(f"{path}: YAML syntax error{where}: {problem}") from None
    except (OSError, OmegaConfBaseException) as exc:  # a scalar document: "Invalid loaded object type"
        raise ConfigError(f"{path}: top level must be a mapping of keys ({exc})") from None
    if not isinstance(conf, DictConfig):
        raise ConfigError(f"{path}: top level must be a mapping of keys, got a list")
    return conf


def _load_yaml_chain(path: str, _stack: tuple[str, ...] = ()) -> DictConfig:
    real = os.path.realpath(path)
    if real in _stack:
        raise ConfigError(f"{path}: 'base' cycle ({' -> '.join(os.path.basename(p) for p in (*_stack, real))})")
    conf = _read_yaml_file(path)
    base = conf.pop(_BASE_KEY, None)
    if base is None:
        return conf
    if not isinstance(base, str) or not base:
        raise ConfigError(f"{path}: 'base' must be a file path, {_got(base)}")
    base_path = base if os.path.isabs(base) else os.path.join(os.path.dirname(path), base)
    if not os.path.exists(base_path):
        raise ConfigError(f"{base_path}: config file not found (base of {path})")
    return OmegaConf.merge(_load_yaml_chain(base_path, (*_stack, real)), conf)


def _override_key(text: str) -> str:
    key, sep, _ = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ConfigError(f"malformed override {text!r}: expected key.sub=value")
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*", key):
        raise ConfigError(f"malformed override {text!r}: bad key {key!r}")
    if key == _BASE_KEY:
        raise ConfigError(f"override {text!r}: 'base' is only allowed inside a YAML file")
    return key


def _apply_overrides(conf: DictConfig, overrides: list[str] | tuple[str, ...]) -> DictConfig:
    for text in overrides:
        key, raw = _override_key(text), text.partition("=")[2]
        try:
            if raw.strip():
                conf.merge_with_dotlist([f"{key}={raw}"])
            else:
                OmegaConf.update(conf, key, "")  # `output_dir=`: the empty string, not null
        except yaml.YAMLError as exc:
            problem = " ".join(str(getattr(exc, "problem", None) or exc).split())
            raise ConfigError(f"override {key}: cannot parse value {raw!r} (YAML syntax error: {problem})") from None
        except OmegaConfBaseException as exc:
            raise ConfigError(f"override {key}: {str(exc).splitlines()[0]}") from None
    return conf


# --------------------------------------------------------------------------- building
def _strict(key: str, value: Any, tp: Any) -> Any:
    """Type-check one leaf as strictly as before OmegaConf: OmegaConf would also take ``1`` for a
    bool, ``5`` for a str and ``'5'`` for an int; it would not take ``1e6`` for an int."""
    base, _ = _unwrap_optional(tp)
    if value is None or (isinstance(value, str) and value.startswith("${")):  # null, or an interpolation
        return value
    if typing.get_origin(base) is list:
        if not isinstance(value, list):
            raise ConfigError(f"{key}: expected {_type_name(tp)}, {_got(value)}")
        return [_strict(f"{key}[{i}]", v, typing.get_args(base)[0]) for i, v in enumerate(value)]
    if base is int and isinstance(value, float) and math.isfinite(value) and value.is_integer():
        return int(value)  # e.g. total_frames=1e6
    if not isinstance(value, (int, float) if base is float else base) or (isinstance(value, bool) and base is not bool):
        raise ConfigError(f"{key}: expected {base.__name__}, {_got(value)}")
    if base is float and not math.isfinite(value):
        raise ConfigError(f"{key}: expected a finite float, got {value!r}")
    return float(value) if base is float else value


#: Keys of mechanisms that were screened, measured no gain and left the library: the value that
#: switched each off (a saved config holding it still loads) and the commit where its code last lived.
REMOVED_KEYS: dict[str, tuple[Any, str]] = {
    "dual.behavior_anchor": (False, "5cc2562"),
    "dual.behavior_max_kl": (None, "16c099d"),
    "dual.target_entropy_coef": (0.0, "b562bbe"),
    "dual.sync_log_std": (True, "72a2db4"),
    "dual.behavior_entropy_coef": (0.0, "e3ecf4d"),
    "dual.behavior_kl_target": (None, "878b42c"),
    "dual.is_clip": (None, "71c4a5d"),
    "dual.target_value_estimator": ("gae", "fe922b2"),
    "dual.adaptive_beta": (False, "94d189e"),
    "dual.adaptive_beta_lr": (0.05, "94d189e"),
    "dual.adaptive_beta_scale": ("linear", "94d189e"),
    "dual.adaptive_beta_alpha_max": (100.0, "94d189e"),
    "dual.adaptive_beta_signal": ("advantage", "94d189e"),
    "novelty.beta_decay_frames": (None, "3b830e0"),
    "novelty.beta_start_frames": (0, "3b830e0"),
}


def _legacy(data: dict) -> dict:
    """Keys of configs written by older versions (see the module docstring)."""
    if "device" in data:
        device = data.pop("device")
        if device != "cpu":
            raise ConfigError(f"device: {device!r} is not supported; the key was removed (everything runs "
                              "on the CPU), drop it or set it to 'cpu'")
    if isinstance(data.get("logger"), dict) and data["logger"].get("backend") == "csv":
        data["logger"]["backend"] = "none"
    for key, (off, commit) in REMOVED_KEYS.items():
        group, _, name = key.partition(".")
        if isinstance(data.get(group), dict) and name in data[group]:
            value = data[group].pop(name)
            if value != off:
                raise ConfigError(f"{key}: {_short(value)} selects a mechanism that measured no gain and left the "
                                  f"library; its code last lived in commit {commit} (git checkout {commit}), "
                                  "BENCHMARKS.md lists its results")
    return data


def _omegaconf_error(exc: OmegaConfBaseException, data: dict) -> ConfigError:
    key = str(exc.full_key or exc.key or "config")
    if isinstance(exc, ConfigKeyError):  # unknown key: name it down to the leaf the user wrote
        value: Any = data
        for part in key.split("."):
            value = value.get(part) if isinstance(value, dict) else None
        while isinstance(value, dict) and len(value) == 1:
            sub, value = next(iter(value.items()))
            key = f"{key}.{sub}"
        return ConfigError(f"unknown key '{key}'{_suggest(key)}")
    leaf = re.sub(r"\[\d+\]$", "", key)
    leaves = _schema().leaves
    if isinstance(exc, ValidationError) and leaf in leaves:
        tp = leaves[leaf][1]
        if leaf != key:
            tp = typing.get_args(_unwrap_optional(tp)[0])[0]
        return ConfigError(f"{key}: expected {_type_name(tp)}, {_got(exc.value)}")
    return ConfigError(f"{key}: {str(exc).splitlines()[0]}")


def _typed(data: Any) -> Config:
    """A :class:`Config` from a nested dict: types checked, ranges not yet."""
    if not isinstance(data, dict):
        raise ConfigError(f"config: expected a mapping of keys, {_got(data)}")
    data = _legacy(copy.deepcopy(data))
    schema = _schema()
    for name in schema.groups:
        if name in data and data[name] is None:  # an empty group in YAML (`trpo:`)
            del data[name]
        elif name in data and not isinstance(data[name], dict):
            raise ConfigError(f"{name}: expected a mapping of {name}.* keys, {_got(data[name])}")
    for key, (_, tp) in schema.leaves.items():
        head, _, tail = key.rpartition(".")
        group = data.get(head) if head else data
        if isinstance(group, dict) and tail in group:
            group[tail] = _strict(key, group[tail], tp)
    try:
        structured = OmegaConf.structured(schema.cls)
        OmegaConf.set_struct(structured, True)
        return OmegaConf.to_object(OmegaConf.merge(structured, data))
    except OmegaConfBaseException as exc:
        raise _omegaconf_error(exc, data) from None


def _check_meta(key: str, value: Any, meta: typing.Mapping[str, Any]) -> None:
    if isinstance(value, list):
        for i, v in enumerate(value):
            _check_meta(f"{key}[{i}]", v, meta)
        return
    if value is None:
        return
    if isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f"{key}: expected a finite float, got {value!r}")
    choices = meta.get("choices")
    if choices is not None and value not in choices:
        raise ConfigError(f"{key}: {_short(value)} is not one of {', '.join(map(repr, choices))}")
    ops = {"gt": (float.__gt__, ">"), "ge": (float.__ge__, ">="), "lt": (float.__lt__, "<"), "le": (float.__le__, "<=")}
    active = [(op, meta[op]) for op in ops if op in meta]
    if any(not ops[op][0](float(value), float(bound)) for op, bound in active):
        raise ConfigError(f"{key}: must be {' and '.join(f'{ops[op][1]} {b}' for op, b in active)}, got {value!r}")


def _apply_variants(cfg: Config, overrides: list[str] | tuple[str, ...] = ()) -> Config:
    """A group with a ``variant`` key and a ``PRESETS`` table (``dual.variant: report``) gets the
    named preset's keys set over the file's; an explicit command-line override of one of them to
    another value contradicts it."""
    for group in _schema().groups:
        section = getattr(cfg, group)
        variant = getattr(section, "variant", None)
        if variant is None:
            continue
        presets = type(section).PRESETS
        if variant not in presets:
            raise ConfigError(f"{group}.variant: {_short(variant)} is not one of {', '.join(map(repr, presets))}")
        preset = presets[variant]
        for text in overrides:
            key = _override_key(text)
            head, _, name = key.partition(".")
            if head == group and name in preset:
                value = getattr(getattr(_typed(_container(_apply_overrides(OmegaConf.create(), [text]))), group), name)
                if value != preset[name]:
                    raise ConfigError(f"{key}: {_short(value)} contradicts {group}.variant={variant}, which sets it "
                                      f"to {_short(preset[name])}; drop one of the two")
        for name, value in preset.items():
            setattr(section, name, value)
    return cfg


# --------------------------------------------------------------------------- cross-field checks
def _near(word: str, options: list[str], cutoff: float = 0.5, fmt: str = "{}") -> str:
    match = difflib.get_close_matches(word, options, n=1, cutoff=cutoff)
    return f" (did you mean '{fmt.format(match[0])}'?)" if match else ""


def _check_env_name(backend: str, name: str) -> None:
    if not name:
        raise ConfigError("env.name: must not be empty")
    if backend == "gym":
        import gymnasium

        import curiosity_rl.envs.sparse  # noqa: F401 - registers the Sparse<Task>-v5 ids

        ids = gymnasium.envs.registry
        if name not in ids:
            raise ConfigError(f"env.name: unknown gymnasium env id {name!r}{_near(name, list(ids))}")
        return
    from curiosity_rl.envs.dm_control import split_dmc_name  # here: importing envs pulls in torchrl

    domain, task = split_dmc_name(name)
    from dm_control import suite

    if domain not in suite._DOMAINS:
        raise ConfigError(f"env.name: unknown dm-control domain {domain!r}{_near(domain, sorted(suite._DOMAINS))}")
    tasks = sorted(t for d, t in suite.ALL_TASKS if d == domain)
    if task not in tasks:
        hint = _near(task, tasks, 0.4, domain + "-{}") or f" (tasks: {', '.join(tasks)})"
        raise ConfigError(f"env.name: unknown dm-control task {task!r} of domain {domain!r}{hint}")


def is_sparse_task(backend: str, name: str) -> bool:
    """Whether ``name`` is one of :mod:`curiosity_rl.envs.sparse`'s ``Sparse<Task>-v5`` ids."""
    from curiosity_rl.envs.sparse import SPARSE_TASKS

    return backend == "gym" and name in {"Sparse" + t for t in SPARSE_TASKS}


def _validate(cfg: Config, overrides: list[str] | tuple[str, ...] = ()) -> Config:
    cfg = _apply_variants(cfg, overrides)
    for key, (f, _) in _schema().leaves.items():
        head, _, tail = key.rpartition(".")
        _check_meta(key, getattr(getattr(cfg, head) if head else cfg, tail), f.metadata)
    c, n, k = cfg.collector, cfg.env.num_envs, cfg.env.action_repeat
    if c.frames_per_batch > c.total_frames:
        raise ConfigError(f"collector.frames_per_batch: {c.frames_per_batch} is larger than "
                          f"collector.total_frames ({c.total_frames})")
    if c.frames_per_batch % (n * k):
        by = f"env.num_envs ({n})" if k == 1 else f"env.num_envs x env.action_repeat ({n} x {k} = {n * k})"
        raise ConfigError(f"collector.frames_per_batch: {c.frames_per_batch} is not divisible by {by}")
    for group in _schema().groups:  # an algorithm group's checks against the rest of the run
        section = getattr(cfg, group)
        if hasattr(section, "check"):
            section.check(cfg)
    _check_env_name(cfg.env.backend, cfg.env.name)
    if cfg.env.sparse_threshold is not None and not is_sparse_task(cfg.env.backend, cfg.env.name):
        raise ConfigError(f"env.sparse_threshold: only a Sparse<Task>-v5 task has a threshold, env.name is "
                          f"{cfg.env.name!r}")
    if not cfg.output_dir:
        cfg.output_dir = default_output_dir(cfg)
    return cfg


def default_output_dir(cfg: Config) -> str:
    """The automatic run directory ``runs/{algorithm}_{env.name}_s{seed}`` (not created)."""
    name = re.sub(r"[^A-Za-z0-9_.-]+", "_", cfg.env.name)
    return os.path.join("runs", f"{cfg.algorithm}_{name}_s{cfg.seed}")


# --------------------------------------------------------------------------- public API
def config_from_dict(data: dict) -> Config:
    """Build and validate a :class:`Config` from a (possibly partial) nested dict.

    Missing keys take their defaults; an empty ``output_dir`` is resolved to
    :func:`default_output_dir`.

    Examples:
        >>> config_from_dict({"trpo": {"max_kl": 0.05}}).trpo.max_kl
        0.05
    """
    return _validate(_typed(data))


def flatten_keys(d: dict, prefix: str = "") -> dict:
    """A nested config dict as ``{"group.key": value}`` (the dotted form of overrides)."""
    out = {}
    for k, v in d.items():
        out.update(flatten_keys(v, f"{prefix}{k}.") if isinstance(v, dict) else {prefix + k: v})
    return out


def config_to_dict(cfg: Config) -> dict:
    """Plain nested dict of a config (lists copied), the inverse of :func:`config_from_dict`."""
    return dataclasses.asdict(cfg)


def _container(conf: DictConfig) -> dict:
    return OmegaConf.to_container(conf)


def load_config(config_path: str | None, overrides: list[str] | tuple[str, ...] = ()) -> Config:
    """Read a YAML config (following ``base:`` chains), apply dotted overrides, validate.

    Args:
        config_path: YAML file, or ``None`` for the defaults.
        overrides: ``key.sub=value`` strings; values are parsed as YAML.

    Raises:
        ConfigError: one-line message naming the bad key or file.

    Examples:
        >>> load_config(None, ["model.hidden_sizes=[32,32]", "dual.sync_kl=null"]).model.hidden_sizes
        [32, 32]
    """
    conf = _load_yaml_chain(config_path) if config_path is not None else OmegaConf.create()
    return _validate(_typed(_container(_apply_overrides(conf, overrides))), overrides)


def save_config(cfg: Config, path: str | os.PathLike) -> None:
    """Write the fully resolved config as YAML (atomically; the parent directory must exist)."""
    from curiosity_rl.training.atomic import atomic_write_text

    atomic_write_text(path, yaml.safe_dump(config_to_dict(cfg), sort_keys=False, default_flow_style=None))


def help_text() -> str:
    """Every dotted key with its type, default and help, grouped by section."""
    lines = ["Configuration keys (set in YAML or as key.sub=value overrides):", "", "[top level]"]
    group = ""
    for key, f, tp in _leaves():
        if "." in key and key.split(".")[0] != group:
            group = key.split(".")[0]
            lines += ["", f"[{group}] {_schema().groups[group].default_factory.__doc__}"]
        default = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
        shown = yaml.safe_dump(default, default_flow_style=True).strip().removesuffix("...").strip()
        choices = f" [choices: {', '.join(f.metadata['choices'])}]" if "choices" in f.metadata else ""
        lines.append(f"  {key} ({_type_name(tp)}, default {shown}): {f.metadata['help']}{choices}")
    lines += ["", "A YAML file may contain 'base: other.yaml' (relative path) to inherit from another file."]
    return "\n".join(lines)


def _resume_key_allowed(key: str) -> bool:
    return any(key == k or (k.endswith(".") and (key.startswith(k) or key == k[:-1])) for k in RESUME_OVERRIDABLE)


def _first_difference(a: dict, b: dict, prefix: str = "") -> str | None:
    for key in a:
        va, vb = a[key], b.get(key)
        if isinstance(va, dict) and isinstance(vb, dict):
            diff = _first_difference(va, vb, f"{prefix}{key}.")
            if diff:
                return diff
        elif va != vb:
            return prefix + key
    return None


class _HelpAction(argparse.Action):
    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=argparse.SUPPRESS, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        print(parser.format_usage().rstrip(), "", help_text(), sep="\n")
        parser.exit(0)


def parse_args(argv: list[str] | None = None, prog: str | None = None) -> tuple[Config, str | None]:
    """Command-line front end: ``[--config PATH] [--resume RUN_DIR] [key.sub=value ...]``.

    ``--help`` prints :func:`help_text` and exits 0; argparse usage errors exit 2.
    With ``--resume RUN_DIR`` the config is ``RUN_DIR/config.yaml`` plus overrides, and only
    ``collector.total_frames``, ``eval.*`` and ``logger.*`` may be overridden; with both
    ``--resume`` and ``--config`` the given config must equal the saved one outside those
    keys. On resume ``output_dir`` is set to ``RUN_DIR``.

    Returns:
        ``(config, resume_dir or None)``.

    Raises:
        ConfigError: invalid configuration (the caller prints ``error: <msg>`` and exits 2).
    """
    parser = argparse.ArgumentParser(prog=prog, add_help=False, description="Train a curiosity_rl agent.")
    parser.add_argument("-h", "--help", action=_HelpAction, help="show every config key and exit")
    parser.add_argument("--config", metavar="PATH", default=None, help="YAML config file")
    parser.add_argument("--resume", metavar="RUN_DIR", default=None,
                        help="resume the run in RUN_DIR (its config.yaml unless --config is given)")
    parser.add_argument("overrides", nargs="*", metavar="key.sub=value", help="dotted overrides")
    args = parser.parse_args(sys.argv[1:] if argv is None else list(argv))
    if args.resume is None:
        return load_config(args.config, args.overrides), None

    run_dir = args.resume
    for key in map(_override_key, args.overrides):
        if not _resume_key_allowed(key):
            raise ConfigError(f"{key}: cannot be overridden on resume (only collector.total_frames, eval.*, logger.*, "
                              "train.nonfinite)")
    if not os.path.isdir(run_dir):
        raise ConfigError(f"{run_dir}: resume directory not found")
    saved_path = os.path.join(run_dir, "config.yaml")
    if not os.path.isfile(saved_path):
        raise ConfigError(f"{saved_path}: config file not found (cannot resume)")
    data = saved = _container(_apply_overrides(_load_yaml_chain(saved_path), args.overrides))
    if args.config is not None:
        data = _container(_apply_overrides(_load_yaml_chain(args.config), args.overrides))
        given, reference = config_to_dict(_typed(data)), config_to_dict(_typed(saved))
        for d in (given, reference):
            d["output_dir"] = ""
            for k in RESUME_OVERRIDABLE:
                head, _, tail = k.rstrip(".").rpartition(".")
                (d[head] if head else d).pop(tail, None)
        diff = _first_difference(given, reference)
        if diff is not None:
            raise ConfigError(f"{diff}: differs between {args.config} and {saved_path} (cannot change on resume)")
    return config_from_dict({**data, "output_dir": run_dir}), run_dir
