"""Online training of a curiosity network on the states an agent visited.

This is step 7 of the report's Algorithm 3 (TRPO-EXP): "periodically update curiosity
network with collected trajectories", so that the novelty (the network's prediction
error, sec. 5.1) of the states the agent keeps visiting decays.
"""
from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.utils import NestedKey
from torch import nn
from torchrl.objectives import LossModule

__all__ = ["NoveltyLoss"]


class NoveltyLoss(LossModule):
    """Trains a novelty model on the next observations of a batch of transitions.

    The loss is the mean novelty (prediction error) of a random subset of the batch's
    ``("next", "observation")`` entries. Next observations are used because the
    intrinsic reward of a transition is the novelty of the state it leads to (see
    :class:`~curiosity_rl.transforms.NoveltyRewardTransform`). Training on a random
    share ``update_fraction`` of the samples follows Burda et al. (2018), who train the
    RND predictor on a random proportion of each batch so that its effective batch size
    does not grow with the number of environments; the report (Algorithm 3) trains on
    all collected states, which is the default ``update_fraction=1.0``.

    The batch may have any batch shape (``[T]``, ``[envs, T]``, a flat replay-buffer
    sample, ...): every element is one sample. Padded positions flagged by the masks
    TorchRL writes (``("collector", "mask")``, see :attr:`loss_mask_key`) are left out, and
    so are samples whose observation has a NaN or an infinity (the loss and the statistics
    are those of the finite samples alone).

    Args:
        novelty_model: an ``nn.Module`` mapping observations ``[..., obs_dim]`` to a
            differentiable novelty ``[..., 1]``, such as
            :class:`~curiosity_rl.modules.novelty.RNDNovelty` or
            :class:`~curiosity_rl.modules.novelty.AutoencoderNovelty`.

    Keyword Args:
        update_fraction: share of the samples, in ``(0, 1]``, used in each call. Exactly
            ``max(1, round(update_fraction * N))`` of the ``N`` samples are drawn
            without replacement (see :meth:`sample_mask`).
        update_obs_stats: if ``True`` (default), each ``forward`` first merges the
            batch's next observations into the model's observation statistics (through
            ``novelty_model.update_obs_stats``), then computes the loss. This is the
            place the statistics are updated: the reward transform never updates them.
            When looping several epochs over the same batch, pass ``False`` and call
            :meth:`update_obs_stats` once per collected batch instead, so that the same
            states are not counted once per epoch.
        generator: optional ``torch.Generator`` that draws the random subsets, for
            reproducible training.

    Returns (from ``forward``): a ``TensorDict`` with ``"loss_novelty"`` (a scalar,
    differentiable w.r.t. the model's trainable parameters) and ``"novelty_mean"`` (the
    detached mean novelty of the whole batch, for logging).

    Examples:
        >>> import torch
        >>> from tensordict import TensorDict
        >>> from curiosity_rl.modules.novelty import RNDNovelty
        >>> from curiosity_rl.objectives.novelty_loss import NoveltyLoss
        >>> model = RNDNovelty(11)
        >>> loss_fn = NoveltyLoss(model, update_fraction=0.25)
        >>> optim = torch.optim.Adam(loss_fn.parameters(), lr=1e-3)
        >>> batch = TensorDict({"next": {"observation": torch.randn(2, 64, 11)}}, [2, 64])
        >>> out = loss_fn(batch)
        >>> sorted(out.keys())
        ['loss_novelty', 'novelty_mean']
        >>> out["loss_novelty"].backward()
        >>> optim.step()
        >>> int(loss_fn.sample_mask(batch.shape).sum())
        32
    """

    @dataclass
    class _AcceptedKeys:
        """Configurable tensordict keys; change them with :meth:`set_keys`.

        Attributes:
            next_observation (NestedKey): where the observations the model is trained
                on are read. Defaults to ``("next", "observation")``.
        """

        next_observation: NestedKey = ("next", "observation")

    default_keys = _AcceptedKeys
    tensor_keys: _AcceptedKeys
    out_keys = ["loss_novelty", "novelty_mean"]

    def __init__(
        self,
        novelty_model: nn.Module,
        *,
        update_fraction: float = 1.0,
        update_obs_stats: bool = True,
        generator: torch.Generator | None = None,
    ):
        if not isinstance(novelty_model, nn.Module):
            raise TypeError(
                f"novelty_model must be an nn.Module, got {type(novelty_model).__name__}."
            )
        if not isinstance(update_fraction, (int, float)) or not 0.0 < update_fraction <= 1.0:
            raise ValueError(
                f"update_fraction must be in (0, 1], got {update_fraction!r}."
            )
        super().__init__()
        self.novelty_model = novelty_model
        self.update_fraction = float(update_fraction)
        self.update_obs_stats_in_forward = bool(update_obs_stats)
        self.generator = generator
        self._in_keys = None

    def _forward_value_estimator_keys(self, **kwargs) -> None:
        # No value estimator here; only refresh the input keys after set_keys.
        self._set_in_keys()

    def _set_in_keys(self) -> None:
        self._in_keys = [self.tensor_keys.next_observation]

    @property
    def in_keys(self):
        if self._in_keys is None:
            self._set_in_keys()
        return self._in_keys

    @in_keys.setter
    def in_keys(self, values):
        self._in_keys = values

    def _get_obs(self, tensordict: TensorDictBase) -> torch.Tensor:
        key = self.tensor_keys.next_observation
        obs = tensordict.get(key, None)
        if obs is None:
            raise KeyError(
                f"NoveltyLoss: the observation key {key!r} is missing from the input "
                "tensordict; remap it with loss.set_keys(next_observation=...)."
            )
        if obs.ndim != tensordict.batch_dims + 1:
            raise ValueError(
                f"NoveltyLoss expects {key!r} of shape [*batch, obs_dim] with batch "
                f"{tuple(tensordict.batch_size)}, got {tuple(obs.shape)}."
            )
        return obs

    @torch.no_grad()
    def update_obs_stats(self, tensordict: TensorDictBase) -> None:
        """Merges the batch's next observations into the model's running statistics."""
        self.novelty_model.update_obs_stats(self._get_obs(tensordict))

    def sample_mask(self, batch_shape: torch.Size | tuple[int, ...]) -> torch.Tensor:
        """The boolean mask of the samples one call trains on.

        Exactly ``max(1, round(update_fraction * N))`` of the ``N = prod(batch_shape)``
        entries are ``True``, picked uniformly without replacement with
        :attr:`generator` (the global RNG when it is ``None``).
        """
        numel = int(torch.Size(batch_shape).numel())
        device = self.generator.device if self.generator is not None else None
        mask = torch.zeros(numel, dtype=torch.bool, device=device)
        if numel == 0:
            return mask.reshape(batch_shape)
        n_used = max(1, round(self.update_fraction * numel))
        if n_used >= numel:
            mask.fill_(True)
        else:
            mask[torch.randperm(numel, generator=self.generator, device=device)[:n_used]] = True
        return mask.reshape(batch_shape)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        obs = self._get_obs(tensordict)
        finite = torch.isfinite(obs).all(-1)
        if not bool(finite.all()):  # leave the non-finite samples out (a flat batch of the rest)
            tensordict, obs = tensordict[finite], obs[finite]
        if self.update_obs_stats_in_forward:
            self.novelty_model.update_obs_stats(obs)
        # One pass over the whole batch: the subset gives the loss, the full batch the
        # logged mean, which is what the reward transform would see.
        novelty = self.novelty_model(obs)
        if novelty.shape != (*tensordict.batch_size, 1):
            raise ValueError(
                f"The novelty model must return [*batch, 1] = "
                f"{[*tensordict.batch_size, 1]}, got {list(novelty.shape)}."
            )
        novelty = novelty.squeeze(-1)
        mask = self.sample_mask(tensordict.batch_size).to(novelty.device)
        loss = self._reduce_loss(novelty, tensordict, mask=mask, reduction="mean")
        return TensorDict(
            {"loss_novelty": loss, "novelty_mean": novelty.detach().mean()},
            batch_size=[],
        )
