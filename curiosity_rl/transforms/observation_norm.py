"""Running observation normalisation as a TorchRL transform.

:func:`curiosity_rl.envs.make_env` appends :class:`RunningObservationNorm` to the env's
transform stack (``normalize_obs``), on the *outer* env of a batched env so that every copy
feeds the same statistics; checkpoints hold its ``state_dict`` as ``obs_norm``.
"""
from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Composite, Unbounded
from torchrl.envs.transforms import Transform

from curiosity_rl.modules.running_stats import RunningMeanStd

__all__ = ["RunningObservationNorm"]


class RunningObservationNorm(Transform):
    """Normalise observations by running mean and std, clipped to ``±clip``.

    Statistics (a :class:`~curiosity_rl.modules.running_stats.RunningMeanStd` under
    ``self.stats``; buffers ``stats.mean``, ``stats.var``, ``stats.count`` in
    ``state_dict``) are updated with every raw observation seen in ``env.step`` and
    ``env.reset`` while the transform is in training mode; ``.eval()`` freezes them. In a
    batched env (transform on the outer env) every copy feeds the same statistics. On a
    partial reset only the envs that were actually reset contribute (the reason this is not
    TorchRL's :class:`~torchrl.envs.VecNorm`, whose reset hook ignores the ``"_reset"``
    mask and counts the copies that were not reset once more).

    Non-finite observations (NaN, ±inf) never enter the statistics (see
    :class:`~curiosity_rl.modules.running_stats.RunningMeanStd`, whose ``num_dropped``
    counts them), and their non-finite entries stay non-finite in the output (not clipped to
    ``±clip``), so that :class:`~curiosity_rl.transforms.NonFiniteGuard` after it still
    sees and flags them.

    Calling the transform on a tensordict (``norm(td)``, e.g. on replay-buffer samples)
    normalises ``in_keys`` with the current statistics and never updates them.

    Args:
        shape: shape of one observation (e.g. ``(11,)``).
        in_keys: observation entries to normalise (default ``["observation"]``).
        out_keys: where to write them (default: in place).
        clip: normalised values are clamped to ``[-clip, clip]``.
        epsilon: initial pseudo-count of the statistics.

    Examples:
        >>> from tensordict import TensorDict
        >>> norm = RunningObservationNorm((2,))
        >>> norm.stats.update(torch.tensor([[0.0, 10.0], [2.0, 30.0]]))
        >>> out = norm(TensorDict(observation=torch.tensor([[1.0, 20.0]]), batch_size=[1]))
        >>> out["observation"].abs().max().item() < 1e-3
        True
    """

    def __init__(
        self,
        shape: tuple[int, ...] | torch.Size,
        in_keys: list | None = None,
        out_keys: list | None = None,
        clip: float = 10.0,
        epsilon: float = 1e-4,
    ):
        in_keys = ["observation"] if in_keys is None else list(in_keys)
        out_keys = list(in_keys) if out_keys is None else list(out_keys)
        super().__init__(in_keys=in_keys, out_keys=out_keys)
        self.clip = float(clip)
        self.shape = torch.Size(shape)
        self.stats = RunningMeanStd(self.shape, epsilon=epsilon)

    # -- pure normalisation (works on any batch) --------------------------------------
    def _apply_transform(self, obs: torch.Tensor) -> torch.Tensor:
        stats = self.stats
        out = obs.sub(stats.mean).div_(stats.var.clamp_min(1e-8).sqrt_()).clamp_(-self.clip, self.clip)
        finite = torch.isfinite(obs)
        if not bool(finite.all()):  # keep NaN / inf visible to the guard downstream
            out = torch.where(finite, out, obs.to(out.dtype))
        return out if out.dtype == obs.dtype else out.to(obs.dtype)

    # -- env hooks: update (if training), then normalise ---------------------------
    def _update(self, obs: torch.Tensor, mask: torch.Tensor | None = None) -> None:
        if not self.training:
            return
        if mask is not None:
            batch_ndim = obs.ndim - len(self.shape)
            mask = mask.to(torch.bool)
            while mask.ndim > batch_ndim:
                mask = mask.any(-1)
            obs = obs[mask.expand(obs.shape[:batch_ndim])]
        # ``self.training`` (this object's flag) is authoritative: TorchRL's spec machinery
        # makes shallow clones of transforms (``Transform.clone`` shares sub-modules) and
        # puts them in eval mode, which flips the shared ``stats`` module's own flag.
        if not self.stats.training:
            self.stats.train(True)
        self.stats.update(obs)

    def _normalise_td(self, next_tensordict: TensorDictBase, mask: torch.Tensor | None) -> TensorDictBase:
        for in_key, out_key in zip(self.in_keys, self.out_keys, strict=True):
            obs = next_tensordict.get(in_key, None)
            if obs is None:
                if self.missing_tolerance:
                    continue
                raise KeyError(f"{type(self).__name__}: {in_key!r} not found in {next_tensordict}")
            self._update(obs, mask)
            next_tensordict.set(out_key, self._apply_transform(obs))
        return next_tensordict

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        return self._normalise_td(next_tensordict, None)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        mask = None
        if tensordict is not None and "_reset" in tensordict.keys():
            mask = tensordict.get("_reset")
        return self._normalise_td(tensordict_reset, mask)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        for in_key, out_key in zip(self.in_keys, self.out_keys, strict=True):
            spec = observation_spec[in_key]
            observation_spec[out_key] = Unbounded(shape=spec.shape, dtype=spec.dtype, device=spec.device)
        return observation_spec

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(keys={self.in_keys}, shape={tuple(self.shape)}, "
                f"clip={self.clip}, training={self.training})")
