"""A novelty model that sees only some features of the observation (``novelty.features``).

Which observation features the novelty model sees decides what its bonus pays for. On
``SparseHalfCheetah-v5`` (:mod:`curiosity_rl.envs.sparse`) the observation holds the torso's x
(feature 0): a model that sees it pays for every new x, backwards as well as forwards; one that
does not pays only for new postures and velocities; one that sees x alone pays only for places
not yet visited, the setting that reaches x > 20 there (``configs/sparse/trpo_rnd_xpos_cheetah.yaml``;
BENCHMARKS.md, "Sparse rewards"). Burda et al. (2018, sec. 2.4) and Tang et al.
(2017, sec. 2) both note that the bonus is only as good as the state features it is computed on;
this wrapper makes the choice a setting, for any :class:`~curiosity_rl.modules.NoveltyModel`.
"""
from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import nn

__all__ = ["ObservationFeatures"]


class ObservationFeatures(nn.Module):
    """``model`` applied to ``obs[..., features]``: novelty, training loss, observation statistics
    and (for a count model) visits all see only those features.

    Args:
        model: a novelty model of ``len(features)`` inputs (``AutoencoderNovelty``, ``RNDNovelty``,
            ``SimHashNovelty``, or any module with their methods).
        features: indices into the observation's last dimension, distinct, in ``[0, obs_dim)``;
            kept in this order.
        obs_dim: size of the full observation.

    Examples:
        >>> import torch
        >>> from curiosity_rl.modules import RNDNovelty
        >>> model = ObservationFeatures(RNDNovelty(3), features=[1, 2, 3], obs_dim=4)
        >>> obs = torch.randn(5, 4)
        >>> moved = obs.clone(); moved[:, 0] += 100.0  # feature 0 is not seen
        >>> torch.equal(model(obs), model(moved))
        True
    """

    def __init__(self, model: nn.Module, features: Sequence[int], obs_dim: int):
        super().__init__()
        features = [int(f) for f in features]
        if not features:
            raise ValueError("features must name at least one observation feature")
        if len(set(features)) != len(features):
            raise ValueError(f"features must be distinct, got {features}")
        if any(not 0 <= f < obs_dim for f in features):
            raise ValueError(f"features must lie in [0, {obs_dim}) for observations of {obs_dim} features, "
                             f"got {features}")
        inner = getattr(model, "obs_dim", len(features))
        if inner != len(features):
            raise ValueError(f"the model takes {inner} features but {len(features)} are selected")
        self.model = model
        self.obs_dim = int(obs_dim)
        self.register_buffer("features", torch.tensor(features, dtype=torch.long))

    @property
    def counts_visits(self) -> bool:
        """Whether the wrapped model is a count model (trained by :meth:`count`)."""
        return bool(getattr(self.model, "counts_visits", False))

    def select(self, obs: torch.Tensor) -> torch.Tensor:
        """The selected features ``[..., len(features)]`` of observations ``[..., obs_dim]``."""
        if not isinstance(obs, torch.Tensor) or obs.ndim == 0 or obs.shape[-1] != self.obs_dim:
            shape = tuple(obs.shape) if isinstance(obs, torch.Tensor) else type(obs).__name__
            raise ValueError(f"ObservationFeatures expects observations of shape [..., {self.obs_dim}], got {shape}.")
        return obs.index_select(-1, self.features)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.model(self.select(obs))

    def loss(self, obs: torch.Tensor) -> torch.Tensor:
        return self.model.loss(self.select(obs))

    def update_obs_stats(self, obs: torch.Tensor) -> None:
        self.model.update_obs_stats(self.select(obs))

    def normalize_obs(self, obs: torch.Tensor) -> torch.Tensor:
        return self.model.normalize_obs(self.select(obs))

    def count(self, obs: torch.Tensor) -> None:
        self.model.count(self.select(obs))

    def extra_repr(self) -> str:
        return f"features={self.features.tolist()}, obs_dim={self.obs_dim}"
