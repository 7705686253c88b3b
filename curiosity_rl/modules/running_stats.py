"""Running mean / variance estimator kept as module buffers.

Used wherever a statistic must survive a checkpoint: the novelty models' observation
normalisation (Burda et al. 2018, sec. 2.4) and the intrinsic reward normalisers of
:class:`~curiosity_rl.transforms.NoveltyRewardTransform`. The update is the parallel
(Chan et al.) merge of a batch's moments into the running ones, so feeding the same
samples in one batch or in many gives the same statistics.
"""
from __future__ import annotations

import torch
from torch import nn


class RunningMeanStd(nn.Module):
    """Running mean and variance over the leading dimensions of the inputs.

    Args:
        shape: the shape of one sample (the trailing dimensions of ``update``'s input).
        epsilon: initial pseudo-count, which keeps the first division finite.

    Buffers ``mean``, ``var`` and ``count`` are in ``state_dict``. ``update`` is a no-op
    when the module is in ``eval()`` mode, so evaluation never moves the statistics.

    Examples:
        >>> stats = RunningMeanStd((3,))
        >>> stats.update(torch.randn(1000, 3) * 2 + 1)
        >>> bool(((stats.mean - 1).abs() < 0.3).all())
        True
    """

    def __init__(self, shape: tuple[int, ...] | torch.Size = (), epsilon: float = 1e-4):
        super().__init__()
        shape = torch.Size(shape)
        self.register_buffer("mean", torch.zeros(shape))
        self.register_buffer("var", torch.ones(shape))
        self.register_buffer("count", torch.tensor(float(epsilon)))

    @property
    def std(self) -> torch.Tensor:
        return self.var.clamp_min(1e-8).sqrt()

    @torch.no_grad()
    def update(self, x: torch.Tensor) -> None:
        if not self.training:
            return
        x = x.detach().to(self.mean.dtype).reshape(-1, *self.mean.shape)
        if x.shape[0] == 0:
            return
        batch_mean = x.mean(0)
        batch_var = x.var(0, unbiased=False)
        batch_count = torch.tensor(float(x.shape[0]), device=x.device)
        delta = batch_mean - self.mean
        total = self.count + batch_count
        new_mean = self.mean + delta * batch_count / total
        m2 = self.var * self.count + batch_var * batch_count + delta.pow(2) * self.count * batch_count / total
        self.mean.copy_(new_mean)
        self.var.copy_(m2 / total)
        self.count.copy_(total)

    def normalize(self, x: torch.Tensor, clip: float | None = None) -> torch.Tensor:
        out = (x - self.mean) / self.std
        if clip is not None:
            out = out.clamp(-clip, clip)
        return out
