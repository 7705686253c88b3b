"""Typed, validated run configuration.

A run is described by one :class:`Config`: a tree of dataclasses whose fields each carry
a one-line help string (``field(metadata={"help": ...})``) and, where relevant, the
allowed choices or range. Defaults follow OpenAI Baselines' TRPO (``trpo_mpi``) as used
by the report.

A configuration is built from, in order of increasing priority:

1. the dataclass defaults;
2. a YAML file, which may name a parent with ``base: other.yaml`` (resolved relative to
   the file that names it, merged recursively with the child winning, chains allowed,
   cycles rejected);
3. dotted command-line overrides ``key.sub=value``, whose value is parsed as YAML
   (``dual.sync_kl=null``, ``model.hidden_sizes=[32,32]``, ``value.lr=1e-4``).

Everything is checked before anything runs (types, ranges, enum choices, cross-field
constraints, that the environment exists); every problem is a :class:`ConfigError` whose
message is one line naming the offending dotted key or file. Nothing here creates files
or directories, except :func:`save_config` writing the file it is asked to write.

YAML note: plain PyYAML reads ``1e-4`` (no dot) as a *string*; the loader used here
resolves such scientific notation as floats, as YAML 1.2 does.

Examples:
    >>> cfg = load_config(None, ["trpo.max_kl=0.02", "env.name=walker-walk", "env.backend=dmc"])
    >>> cfg.trpo.max_kl, cfg.env.name, cfg.output_dir
    (0.02, 'walker-walk', 'runs/trpo_walker-walk_s0')
    >>> load_config(None, ["trpo.max_kll=0.02"])
    Traceback (most recent call last):
    ...
    curiosity_rl.training.config.ConfigError: unknown key 'trpo.max_kll' (did you mean 'trpo.max_kl'?)
    >>> config_from_dict(config_to_dict(cfg)) == cfg
    True
"""
from __future__ import annotations

import argparse
import dataclasses
import difflib
import math
import os
import re
import sys
import types
import typing
from dataclasses import dataclass, field
from typing import Any

import yaml

__all__ = [
    "ConfigError",
    "Config",
    "EnvConfig",
    "CollectorConfig",
    "ModelConfig",
    "TRPOConfig",
    "ValueConfig",
    "PPOConfig",
    "NoveltyConfig",
    "DualConfig",
    "EvalConfig",
    "CheckpointConfig",
    "LoggerConfig",
    "load_config",
    "config_from_dict",
    "config_to_dict",
    "flatten_keys",
    "save_config",
    "default_output_dir",
    "help_text",
    "parse_args",
    "RESUME_OVERRIDABLE",
]


class ConfigError(Exception):
    """An invalid configuration; the message is one line naming the dotted key or file."""

    def __init__(self, message: str):
        super().__init__(" ".join(str(message).split()))


def _f(default: Any, help: str, **meta: Any) -> Any:
    """A dataclass field with a help string and optional validation metadata.

    Recognised metadata: ``choices`` (allowed values), ``gt``/``ge``/``lt``/``le``
    (numeric bounds; also applied to every element of a list field).
    """
    meta["help"] = help
    if isinstance(default, list):
        return field(default_factory=lambda d=tuple(default): list(d), metadata=meta)
    return field(default=default, metadata=meta)


# --------------------------------------------------------------------------- groups
@dataclass
class EnvConfig:
    """Environment: which task, how many copies, observation preprocessing."""

    backend: str = _f("gym", "simulator: 'gym' (gymnasium id) or 'dmc' (dm-control suite)",
                      choices=("gym", "dmc"))
    name: str = _f("Hopper-v5", "gymnasium id (e.g. Hopper-v5), or 'domain-task' for dm-control "
                   "(e.g. walker-walk, cartpole-swingup_sparse; split on the first '-')")
    num_envs: int = _f(1, "number of environment copies stepped together (see env.vectorization)", ge=1)
    vectorization: str = _f("auto", "how copies are stepped when num_envs > 1: 'gym_sync' (one in-process "
                            "gymnasium SyncVectorEnv; dm-control tasks through a flat-observation adapter), "
                            "'serial' (TorchRL SerialEnv), or 'auto' (= gym_sync)",
                            choices=("auto", "serial", "gym_sync"))
    normalize_obs: bool = _f(True, "normalise observations with running mean/std (clipped to +-10)")
    max_episode_steps: int | None = _f(None, "episode step limit; null = the task's own limit "
                                       "(gymnasium TimeLimit, dm-control 1000 steps); counts simulator steps", ge=1)
    action_repeat: int = _f(1, "apply each policy action for this many simulator steps, summing the rewards "
                            "(dm-control's action repeat). collector.* and eval.every_frames count simulator "
                            "frames, as TorchRL's frame_skip does; the collector gets 1/action_repeat of them "
                            "as policy steps, and value.gamma discounts per policy step", ge=1)


@dataclass
class CollectorConfig:
    """Data collection budget."""

    total_frames: int = _f(1_000_000, "total environment steps (summed over envs) of the run", ge=1)
    frames_per_batch: int = _f(1024, "environment steps per policy iteration (summed over envs)", ge=1)


@dataclass
class ModelConfig:
    """Policy and value networks (separate MLPs, Gaussian policy with state-independent std)."""

    hidden_sizes: list[int] = _f([64, 64], "hidden layer widths of the policy and value MLPs", ge=1)
    activation: str = _f("tanh", "hidden activation", choices=("tanh", "relu", "elu"))
    init_log_std: float = _f(0.0, "initial log standard deviation of the Gaussian policy")


@dataclass
class TRPOConfig:
    """Trust-region policy step (natural gradient by conjugate gradient + line search)."""

    max_kl: float = _f(0.01, "trust-region radius: max mean KL(old || new) per update", gt=0)
    cg_iters: int = _f(10, "conjugate-gradient iterations", ge=1)
    cg_damping: float = _f(0.1, "damping added to the Fisher-vector product (F + damping*I)", ge=0)
    backtrack_coef: float = _f(0.8, "line-search step shrink factor, in (0, 1)", gt=0, lt=1)
    max_backtracks: int = _f(10, "maximum line-search shrink steps", ge=1)
    normalize_advantage: bool = _f(True, "standardise advantages over the batch")
    fvp_subsample: float = _f(1.0, "fraction of the batch used for Fisher-vector products, in (0, 1]",
                              gt=0, le=1)


@dataclass
class ValueConfig:
    """Value function and advantage estimation (GAE)."""

    gamma: float = _f(0.99, "discount factor, in (0, 1]", gt=0, le=1)
    lmbda: float = _f(0.98, "GAE lambda, in (0, 1]", gt=0, le=1)
    lr: float = _f(1e-3, "Adam learning rate of the value network", gt=0)
    epochs: int = _f(5, "value-regression epochs per iteration", ge=1)
    minibatch_size: int = _f(64, "value-regression minibatch size", ge=1)
    loss_type: str = _f("l2", "value regression loss", choices=("l1", "l2", "smooth_l1"))


@dataclass
class PPOConfig:
    """PPO (clipped surrogate), the baseline first-order algorithm."""

    clip_epsilon: float = _f(0.2, "probability-ratio clipping range", gt=0)
    epochs: int = _f(10, "optimisation epochs per iteration", ge=1)
    minibatch_size: int = _f(64, "minibatch size", ge=1)
    lr: float = _f(3e-4, "Adam learning rate (policy and value)", gt=0)
    entropy_coeff: float = _f(0.0, "entropy bonus coefficient", ge=0)
    max_grad_norm: float = _f(0.5, "gradient-norm clipping threshold", gt=0)


@dataclass
class NoveltyConfig:
    """Novelty (curiosity) bonus of trpo_exp / dual_trpo: prediction error of a learned model."""

    model: str = _f("rnd", "novelty model: 'ae' (autoencoder reconstruction) or 'rnd' "
                    "(random network distillation)", choices=("ae", "rnd"))
    beta: float = _f(1.0, "weight of the intrinsic reward added to the extrinsic one (>= 0)", ge=0)
    normalization: str = _f("reward_std", "intrinsic reward scaling: none, by running reward std, "
                            "or by running std of the discounted intrinsic return",
                            choices=("none", "reward_std", "return_std"))
    hidden_sizes: list[int] = _f([64, 64], "hidden layer widths of the novelty networks", ge=1)
    embedding_dim: int = _f(64, "output (embedding / bottleneck) size of the novelty networks", ge=1)
    lr: float = _f(1e-4, "Adam learning rate of the novelty model", gt=0)
    update_every: int = _f(1, "train the novelty model every this many iterations (>= 1)", ge=1)
    update_epochs: int = _f(1, "novelty-model epochs per update", ge=1)
    update_fraction: float = _f(0.25, "fraction of the batch used per novelty update, in (0, 1]",
                                gt=0, le=1)
    gamma: float = _f(0.99, "discount of the intrinsic return (return_std normalisation and the "
                      "intrinsic critic), in (0, 1]", gt=0, le=1)
    intrinsic_critic: bool = _f(False, "give the intrinsic reward its own critic and advantage stream, "
                                "A = A_ext + beta*A_int (Burda et al.), instead of one critic on r + beta*r_int")
    episodic: bool = _f(False, "with intrinsic_critic: intrinsic returns stop at episode ends "
                        "(false = non-episodic, Burda et al.)")
    warmup_frames: int = _f(0, "random-policy frames run before training to initialise the observation "
                            "statistics (env normaliser and novelty model); not counted in total_frames", ge=0)


@dataclass
class DualConfig:
    """Dual TRPO: an exploration policy collects, a target policy learns off-policy."""

    sync_every: int | None = _f(10, "copy the target policy into the exploration policy every this many "
                                "iterations (>= 1); null = no schedule (sync only on sync_kl, or never)", ge=1)
    sync_kl: float | None = _f(None, "also sync when the mean KL(target || exploration) on the batch "
                               "exceeds this; null = sync on the sync_every schedule only", gt=0)
    sync_critic: bool = _f(True, "a sync also copies the target's critic (a value of r alone) into the "
                           "exploration policy's (a value of r + beta*r_int); false = copy the actor only")
    is_clip: float | None = _f(None, "truncation c of the target's importance ratio, min(pi/mu, c); "
                               "null = untruncated (the report's eq. 6.2)", gt=0)
    target_value_estimator: str = _f("gae", "the target's estimator: 'gae' (GAE on the behaviour data, the report), "
                                     "'vtrace' (V-trace critic targets, GAE advantages), or 'traced_gae' "
                                     "(advantages and critic targets from GAE with traces cut by min(1, pi/mu))",
                                     choices=("gae", "vtrace", "traced_gae"))
    behavior_kl_coef: float = _f(0.0, "lambda of a KL(mu || pi) penalty in the exploration policy's step "
                                 "(DeRL); 0 = none (the report)", ge=0)
    ess_min: float | None = _f(None, "effective-sample-size guard: below this ESS the target's trust region "
                               "shrinks to max_kl * ESS / ess_min; null = off", gt=0, le=1)


@dataclass
class EvalConfig:
    """Deterministic evaluation on a separate environment."""

    episodes: int = _f(5, "episodes per evaluation (>= 1)", ge=1)
    every_frames: int = _f(50_000, "evaluate every this many collected frames (>= 1)", ge=1)


@dataclass
class CheckpointConfig:
    """Checkpointing for resume."""

    every_iterations: int = _f(10, "save a checkpoint every this many iterations (>= 1)", ge=1)


@dataclass
class LoggerConfig:
    """Metrics logging."""

    backend: str = _f("csv", "where metrics rows go besides metrics.csv (always written): 'csv' = "
                      "nowhere else, 'tensorboard' (RUN_DIR/tensorboard), 'wandb' (offline, RUN_DIR/wandb)",
                      choices=("csv", "tensorboard", "wandb"))
    progress_bar: bool = _f(True, "show a tqdm progress bar")
    video_every_frames: int | None = _f(None, "record one deterministic episode as RUN_DIR/videos/"
                                        "frames_<F>.mp4 every this many frames and at the end "
                                        "(needs MUJOCO_GL=egl headless); null = no videos", ge=1)
    wandb_project: str = _f("curiosity_rl", "W&B project name (backend 'wandb', offline mode)")


@dataclass
class Config:
    """Complete configuration of one training run."""

    algorithm: str = _f("trpo", "algorithm to train", choices=("trpo", "ppo", "trpo_exp", "dual_trpo"))
    seed: int = _f(0, "random seed (torch, environments)", ge=0)
    output_dir: str = _f("", "run directory; empty = runs/{algorithm}_{env.name}_s{seed}")
    torch_threads: int = _f(1, "torch.set_num_threads value", ge=1)
    device: str = _f("cpu", "torch device for the networks (cpu, cuda, cuda:N)")
    env: EnvConfig = field(default_factory=EnvConfig, metadata={"help": EnvConfig.__doc__})
    collector: CollectorConfig = field(default_factory=CollectorConfig,
                                       metadata={"help": CollectorConfig.__doc__})
    model: ModelConfig = field(default_factory=ModelConfig, metadata={"help": ModelConfig.__doc__})
    trpo: TRPOConfig = field(default_factory=TRPOConfig, metadata={"help": TRPOConfig.__doc__})
    value: ValueConfig = field(default_factory=ValueConfig, metadata={"help": ValueConfig.__doc__})
    ppo: PPOConfig = field(default_factory=PPOConfig, metadata={"help": PPOConfig.__doc__})
    novelty: NoveltyConfig = field(default_factory=NoveltyConfig, metadata={"help": NoveltyConfig.__doc__})
    dual: DualConfig = field(default_factory=DualConfig, metadata={"help": DualConfig.__doc__})
    eval: EvalConfig = field(default_factory=EvalConfig, metadata={"help": EvalConfig.__doc__})
    checkpoint: CheckpointConfig = field(default_factory=CheckpointConfig,
                                         metadata={"help": CheckpointConfig.__doc__})
    logger: LoggerConfig = field(default_factory=LoggerConfig, metadata={"help": LoggerConfig.__doc__})


#: Keys that may change when resuming a run: dotted leaves, or group prefixes ending in '.'.
RESUME_OVERRIDABLE: tuple[str, ...] = ("collector.total_frames", "eval.", "logger.")

_BASE_KEY = "base"


# --------------------------------------------------------------------------- schema helpers
def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _is_group(tp: Any) -> bool:
    return isinstance(tp, type) and dataclasses.is_dataclass(tp)


def _unwrap_optional(tp: Any) -> tuple[Any, bool]:
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(tp)) == 2:
            return args[0], True
    return tp, False


def _type_name(tp: Any) -> str:
    base, optional = _unwrap_optional(tp)
    if typing.get_origin(base) is list:
        (elem,) = typing.get_args(base)
        name = f"list[{elem.__name__}]"
    else:
        name = base.__name__
    return f"{name} | None" if optional else name


def _leaves(cls: type = Config, prefix: str = "") -> list[tuple[str, dataclasses.Field, Any]]:
    """All (dotted key, field, type) leaves of a config dataclass, in declaration order."""
    out = []
    hints = _hints(cls)
    for f in dataclasses.fields(cls):
        tp = hints[f.name]
        if _is_group(tp):
            out.extend(_leaves(tp, f"{prefix}{f.name}."))
        else:
            out.append((prefix + f.name, f, tp))
    return out


def _all_keys() -> list[str]:
    keys = [k for k, _, _ in _leaves()]
    keys += [f.name for f in dataclasses.fields(Config) if _is_group(_hints(Config)[f.name])]
    return keys


def _suggest(key: str) -> str:
    match = difflib.get_close_matches(key, _all_keys(), n=1, cutoff=0.6)
    if not match:  # a typo in the last component only: compare against siblings
        head, _, tail = key.rpartition(".")
        siblings = [k.rpartition(".")[2] for k in _all_keys() if k.rpartition(".")[0] == head]
        near = difflib.get_close_matches(tail, siblings, n=1, cutoff=0.6)
        match = [f"{head}.{near[0]}" if head else near[0]] if near else []
    return f" (did you mean '{match[0]}'?)" if match else ""


def _short_repr(value: Any, limit: int = 60) -> str:
    r = repr(value)
    return r if len(r) <= limit else r[: limit - 3] + "..."


def _got(value: Any) -> str:
    return f"got {type(value).__name__} {_short_repr(value)}"


# --------------------------------------------------------------------------- YAML
class _Loader(yaml.SafeLoader):
    """SafeLoader that also reads YAML 1.2 floats such as ``1e-4`` as floats."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def _yaml_load(text: str) -> Any:
    return yaml.load(text, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass


def _yaml_error(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    return f"YAML syntax error{where}: {problem}"


def _read_yaml_file(path: str) -> dict:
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
        data = _yaml_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: {_yaml_error(exc)}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: top level must be a mapping of keys, {_got(data)}")
    return data


def _deep_merge(parent: dict, child: dict) -> dict:
    """Recursive merge, child wins; a non-mapping value replaces whatever was there."""
    out = dict(parent)
    for key, value in child.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def _load_yaml_chain(path: str, _stack: tuple[str, ...] = ()) -> dict:
    real = os.path.realpath(path)
    if real in _stack:
        chain = " -> ".join(os.path.basename(p) for p in (*_stack, real))
        raise ConfigError(f"{path}: 'base' cycle ({chain})")
    data = _read_yaml_file(path)
    base = data.pop(_BASE_KEY, None)
    if base is None:
        return data
    if not isinstance(base, str) or not base:
        raise ConfigError(f"{path}: 'base' must be a file path, {_got(base)}")
    base_path = base if os.path.isabs(base) else os.path.join(os.path.dirname(path), base)
    if not os.path.exists(base_path):
        raise ConfigError(f"{base_path}: config file not found (base of {path})")
    parent = _load_yaml_chain(base_path, (*_stack, real))
    return _deep_merge(parent, data)


# --------------------------------------------------------------------------- overrides
def _parse_override(text: str) -> tuple[str, Any]:
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ConfigError(f"malformed override {text!r}: expected key.sub=value")
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*", key):
        raise ConfigError(f"malformed override {text!r}: bad key {key!r}")
    if key == _BASE_KEY:
        raise ConfigError(f"override {text!r}: 'base' is only allowed inside a YAML file")
    try:
        value = _yaml_load(raw) if raw.strip() else ""
    except yaml.YAMLError as exc:
        raise ConfigError(f"override {key}: cannot parse value {raw!r} ({_yaml_error(exc)})") from None
    return key, value


def _nest(key: str, value: Any) -> dict:
    for part in reversed(key.split(".")):
        value = {part: value}
    return value


def _apply_overrides(data: dict, overrides: list[str]) -> dict:
    for text in overrides:
        key, value = _parse_override(text)
        data = _deep_merge(data, _nest(key, value))
    return data


# --------------------------------------------------------------------------- building
def _convert(key: str, value: Any, tp: Any) -> Any:
    """Check (and lightly coerce) one leaf value against its annotated type."""
    base, optional = _unwrap_optional(tp)
    if value is None:
        if optional:
            return None
        raise ConfigError(f"{key}: expected {_type_name(tp)}, got None")
    if typing.get_origin(base) is list:
        (elem,) = typing.get_args(base)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{key}: expected {_type_name(tp)}, {_got(value)}")
        return [_convert(f"{key}[{i}]", v, elem) for i, v in enumerate(value)]
    if base is bool:
        if isinstance(value, bool):
            return value
        raise ConfigError(f"{key}: expected bool, {_got(value)}")
    if base is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        if isinstance(value, float) and math.isfinite(value) and value.is_integer():
            return int(value)  # e.g. total_frames=1e6
        raise ConfigError(f"{key}: expected int, {_got(value)}")
    if base is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            value = float(value)
            if not math.isfinite(value):
                raise ConfigError(f"{key}: expected a finite float, got {value!r}")
            return value
        raise ConfigError(f"{key}: expected float, {_got(value)}")
    if base is str:
        if isinstance(value, str):
            return value
        raise ConfigError(f"{key}: expected str, {_got(value)}")
    raise TypeError(f"unsupported config type {tp!r} for {key}")  # programming error


def _check_meta(key: str, value: Any, meta: typing.Mapping[str, Any]) -> None:
    if value is None:
        return
    if isinstance(value, list):
        for i, v in enumerate(value):
            _check_meta(f"{key}[{i}]", v, meta)
        return
    choices = meta.get("choices")
    if choices is not None and value not in choices:
        allowed = ", ".join(repr(c) for c in choices)
        raise ConfigError(f"{key}: {_short_repr(value)} is not one of {allowed}")
    checks = {"gt": (lambda v, b: v > b, ">"), "ge": (lambda v, b: v >= b, ">="),
              "lt": (lambda v, b: v < b, "<"), "le": (lambda v, b: v <= b, "<=")}
    active = [(op, meta[op]) for op in checks if op in meta]
    if any(not checks[op][0](value, bound) for op, bound in active):
        bounds = " and ".join(f"{checks[op][1]} {bound}" for op, bound in active)
        raise ConfigError(f"{key}: must be {bounds}, got {value!r}")


def _build(cls: type, data: Any, prefix: str = "") -> Any:
    where = prefix.rstrip(".") or "config"
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: expected a mapping of {prefix or ''}* keys, {_got(data)}")
    hints = _hints(cls)
    names = {f.name: f for f in dataclasses.fields(cls)}
    for key in data:
        if not isinstance(key, str) or key not in names:
            dotted, value = f"{prefix}{key}", data[key]
            while isinstance(value, dict) and len(value) == 1:  # name the full dotted key
                sub, value = next(iter(value.items()))
                dotted = f"{dotted}.{sub}"
            raise ConfigError(f"unknown key '{dotted}'{_suggest(dotted)}")
    kwargs = {}
    for name, f in names.items():
        if name not in data:
            continue
        tp = hints[name]
        dotted = prefix + name
        if _is_group(tp):
            kwargs[name] = _build(tp, data[name], dotted + ".")
        else:
            value = _convert(dotted, data[name], tp)
            _check_meta(dotted, value, f.metadata)
            kwargs[name] = value
    return cls(**kwargs)


def _check_defaults_meta(obj: Any, prefix: str = "") -> None:
    """Range/choice checks on every leaf (also those left at their defaults)."""
    hints = _hints(type(obj))
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if _is_group(hints[f.name]):
            _check_defaults_meta(value, f"{prefix}{f.name}.")
        else:
            _check_meta(prefix + f.name, _convert(prefix + f.name, value, hints[f.name]), f.metadata)


# --------------------------------------------------------------------------- cross-field checks
def split_dmc_name(name: str) -> tuple[str, str]:
    """Split a dm-control ``domain-task`` name on its first '-' (``cartpole-swingup_sparse``)."""
    domain, sep, task = name.partition("-")
    if not sep or not domain or not task:
        raise ConfigError(
            f"env.name: dm-control names are 'domain-task' (e.g. 'walker-walk'), got {name!r}"
        )
    return domain, task


def _check_gym_name(name: str) -> None:
    import gymnasium

    registry = gymnasium.envs.registry
    if name in registry:
        return
    match = difflib.get_close_matches(name, list(registry.keys()), n=1, cutoff=0.5)
    hint = f" (did you mean '{match[0]}'?)" if match else ""
    raise ConfigError(f"env.name: unknown gymnasium env id {name!r}{hint}")


def _check_dmc_name(name: str) -> None:
    domain, task = split_dmc_name(name)
    from dm_control import suite

    domains = sorted(suite._DOMAINS)
    if domain not in domains:
        match = difflib.get_close_matches(domain, domains, n=1, cutoff=0.5)
        hint = f" (did you mean '{match[0]}'?)" if match else ""
        raise ConfigError(f"env.name: unknown dm-control domain {domain!r}{hint}")
    tasks = sorted(t for d, t in suite.ALL_TASKS if d == domain)
    if task not in tasks:
        match = difflib.get_close_matches(task, tasks, n=1, cutoff=0.4)
        hint = f" (did you mean '{domain}-{match[0]}'?)" if match else f" (tasks: {', '.join(tasks)})"
        raise ConfigError(f"env.name: unknown dm-control task {task!r} of domain {domain!r}{hint}")


def _check_device(device: str) -> None:
    if not re.fullmatch(r"cpu|cuda(:\d+)?|mps", device):
        raise ConfigError(f"device: expected 'cpu', 'cuda' or 'cuda:N', got {device!r}")
    if device.startswith("cuda") or device == "mps":
        import torch

        if device.startswith("cuda"):
            if not torch.cuda.is_available():
                raise ConfigError(f"device: {device!r} requested but CUDA is not available")
            idx = int(device.split(":")[1]) if ":" in device else 0
            if idx >= torch.cuda.device_count():
                raise ConfigError(f"device: {device!r} but only {torch.cuda.device_count()} CUDA devices")
        elif not torch.backends.mps.is_available():
            raise ConfigError("device: 'mps' requested but MPS is not available")


def _validate(cfg: Config) -> None:
    _check_defaults_meta(cfg)
    c = cfg.collector
    if c.frames_per_batch > c.total_frames:
        raise ConfigError(
            f"collector.frames_per_batch: {c.frames_per_batch} is larger than "
            f"collector.total_frames ({c.total_frames})"
        )
    n, k = cfg.env.num_envs, cfg.env.action_repeat
    if c.frames_per_batch % (n * k):
        by = f"env.num_envs ({n})" if k == 1 else f"env.num_envs x env.action_repeat ({n} x {k} = {n * k})"
        raise ConfigError(f"collector.frames_per_batch: {c.frames_per_batch} is not divisible by {by}")
    if not cfg.env.name:
        raise ConfigError("env.name: must not be empty")
    if cfg.env.backend == "gym":
        _check_gym_name(cfg.env.name)
    else:
        _check_dmc_name(cfg.env.name)
    _check_device(cfg.device)


def default_output_dir(cfg: Config) -> str:
    """The automatic run directory ``runs/{algorithm}_{env.name}_s{seed}`` (not created)."""
    name = re.sub(r"[^A-Za-z0-9_.-]+", "_", cfg.env.name)
    return os.path.join("runs", f"{cfg.algorithm}_{name}_s{cfg.seed}")


def _finalise(cfg: Config) -> Config:
    _validate(cfg)
    if not cfg.output_dir:
        cfg.output_dir = default_output_dir(cfg)
    return cfg


# --------------------------------------------------------------------------- public API
def config_from_dict(data: dict) -> Config:
    """Build and validate a :class:`Config` from a (possibly partial) nested dict.

    Missing keys take their defaults; an empty ``output_dir`` is resolved to
    :func:`default_output_dir`.

    Examples:
        >>> config_from_dict({"trpo": {"max_kl": 0.05}}).trpo.max_kl
        0.05
    """
    return _finalise(_build(Config, data))


def flatten_keys(d: dict, prefix: str = "") -> dict:
    """A nested config dict as ``{"group.key": value}`` (the dotted form of overrides)."""
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flatten_keys(v, f"{prefix}{k}."))
        else:
            out[prefix + k] = v
    return out


def config_to_dict(cfg: Config) -> dict:
    """Plain nested dict of a config (lists copied), the inverse of :func:`config_from_dict`."""
    return dataclasses.asdict(cfg)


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
    data = _load_yaml_chain(config_path) if config_path is not None else {}
    data = _apply_overrides(data, list(overrides))
    return config_from_dict(data)


def save_config(cfg: Config, path: str | os.PathLike) -> None:
    """Write the fully resolved config as YAML (atomically; the parent directory must exist)."""
    path = os.fspath(path)
    text = yaml.safe_dump(config_to_dict(cfg), sort_keys=False, default_flow_style=None)
    tmp = f"{path}.tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
    os.replace(tmp, path)


def help_text() -> str:
    """Every dotted key with its type, default and help, grouped by section."""
    lines = ["Configuration keys (set in YAML or as key.sub=value overrides):", ""]
    hints = _hints(Config)
    top = [f for f in dataclasses.fields(Config) if not _is_group(hints[f.name])]
    groups = [f for f in dataclasses.fields(Config) if _is_group(hints[f.name])]

    def describe(key: str, f: dataclasses.Field, tp: Any) -> str:
        default = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
        text = f"  {key} ({_type_name(tp)}, default {yaml.safe_dump(default, default_flow_style=True).strip().removesuffix('...').strip()}): {f.metadata['help']}"
        if "choices" in f.metadata:
            text += f" [choices: {', '.join(f.metadata['choices'])}]"
        return text

    lines.append("[top level]")
    lines += [describe(f.name, f, hints[f.name]) for f in top]
    for g in groups:
        lines += ["", f"[{g.name}] {g.metadata['help']}"]
        lines += [describe(k, f, tp) for k, f, tp in _leaves(hints[g.name], g.name + ".")]
    lines += ["", "A YAML file may contain 'base: other.yaml' (relative path) to inherit from another file."]
    return "\n".join(lines)


def _resume_key_allowed(key: str) -> bool:
    return any(key == k or (k.endswith(".") and (key.startswith(k) or key == k[:-1]))
               for k in RESUME_OVERRIDABLE)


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
        print(parser.format_usage().rstrip())
        print()
        print(help_text())
        parser.exit(0)


def _make_parser(prog: str | None = None) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=prog, add_help=False,
                                     description="Train a curiosity_rl agent.")
    parser.add_argument("-h", "--help", action=_HelpAction, help="show every config key and exit")
    parser.add_argument("--config", metavar="PATH", default=None, help="YAML config file")
    parser.add_argument("--resume", metavar="RUN_DIR", default=None,
                        help="resume the run in RUN_DIR (its config.yaml unless --config is given)")
    parser.add_argument("overrides", nargs="*", metavar="key.sub=value", help="dotted overrides")
    return parser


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
    args = _make_parser(prog).parse_args(sys.argv[1:] if argv is None else list(argv))
    if args.resume is None:
        return load_config(args.config, args.overrides), None

    run_dir = args.resume
    for text in args.overrides:
        key, _ = _parse_override(text)
        if not _resume_key_allowed(key):
            raise ConfigError(
                f"{key}: cannot be overridden on resume (only collector.total_frames, eval.*, logger.*)"
            )
    if not os.path.isdir(run_dir):
        raise ConfigError(f"{run_dir}: resume directory not found")
    saved_path = os.path.join(run_dir, "config.yaml")
    if not os.path.isfile(saved_path):
        raise ConfigError(f"{saved_path}: config file not found (cannot resume)")
    saved = _apply_overrides(_load_yaml_chain(saved_path), args.overrides)
    if args.config is None:
        data = saved
    else:
        data = _apply_overrides(_load_yaml_chain(args.config), args.overrides)
        given, reference = config_to_dict(_build(Config, data)), config_to_dict(_build(Config, saved))
        for d in (given, reference):
            d["output_dir"] = ""
            for k in RESUME_OVERRIDABLE:
                if k.endswith("."):
                    d.pop(k[:-1], None)
                else:
                    head, _, tail = k.rpartition(".")
                    d[head].pop(tail, None)
        diff = _first_difference(given, reference)
        if diff is not None:
            raise ConfigError(
                f"{diff}: differs between {args.config} and {saved_path} (cannot change on resume)"
            )
    data = _deep_merge(data, {"output_dir": run_dir})
    return config_from_dict(data), run_dir
