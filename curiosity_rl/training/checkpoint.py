"""Atomic checkpoints of a run, and their validation on resume."""
from __future__ import annotations

import os
import random
from pathlib import Path

import numpy as np
import torch

from curiosity_rl.training.atomic import atomic_open

__all__ = ["CheckpointError", "save_checkpoint", "load_checkpoint", "rng_state", "set_rng_state", "FORMAT_VERSION"]

FORMAT_VERSION = 1
_REQUIRED = ("format_version", "algorithm", "env", "frames", "iteration", "modules", "optimizers", "rng")


class CheckpointError(Exception):
    """A checkpoint that is missing, unreadable, or does not belong to this run's config."""


def rng_state() -> dict:
    return {"torch": torch.get_rng_state(), "numpy": np.random.get_state(), "python": random.getstate()}


def set_rng_state(state: dict) -> None:
    torch.set_rng_state(state["torch"])
    np.random.set_state(state["numpy"])
    random.setstate(state["python"])


def save_checkpoint(path: str | os.PathLike, payload: dict) -> None:
    """Write ``payload`` to ``path`` atomically (:func:`~curiosity_rl.training.atomic.atomic_open`:
    a temp file in the same directory, fsync, then ``os.replace``), so a kill at any moment
    leaves either the old or the new file."""
    with atomic_open(path, "wb") as f:
        torch.save({"format_version": FORMAT_VERSION, **payload}, f)


def load_checkpoint(path: str | os.PathLike, *, algorithm: str | None = None, env: str | None = None) -> dict:
    """Load and check a checkpoint written by :func:`save_checkpoint`.

    ``algorithm`` / ``env``, when given, must be the ones the checkpoint was written for
    (a resumed run passes its config's; an evaluation of a run directory passes neither).

    Raises:
        CheckpointError: the file is missing or corrupt, is not one of ours, or was written
            for another algorithm or environment.
    """
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no checkpoint at {path}")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as exc:  # torch raises several types for truncated / garbage files
        raise CheckpointError(f"checkpoint {path} is unreadable ({type(exc).__name__}: {exc})") from None
    if not isinstance(payload, dict) or any(k not in payload for k in _REQUIRED):
        raise CheckpointError(f"checkpoint {path} is not a curiosity_rl checkpoint (missing fields)")
    if payload["format_version"] != FORMAT_VERSION:
        raise CheckpointError(f"checkpoint {path} has format {payload['format_version']}, expected {FORMAT_VERSION}")
    if (algorithm is not None and payload["algorithm"] != algorithm) or (env is not None and payload["env"] != env):
        raise CheckpointError(
            f"checkpoint {path} is for algorithm={payload['algorithm']!r} env={payload['env']!r}, "
            f"but the config says algorithm={algorithm!r} env={env!r}"
        )
    return payload
