"""Running mean / variance estimator kept as module buffers.

Used wherever a statistic must survive a checkpoint: the novelty models' observation
normalisation (Burda et al. 2018, sec. 2.4) and the intrinsic reward normalisers of
:class:`~curiosity_rl.transforms.NoveltyRewardTransform`. The update is the parallel
(Chan et al.) merge of a batch's moments into the running ones, so feeding the same
samples in one batch or in many gives the same statistics. Rows holding a NaN or an
infinity are left out of the update and counted in the ``num_dropped`` buffer, so one
poisoned sample never moves (or poisons) the statistics.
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
    Samples (rows of ``shape``) with any non-finite entry are skipped; the non-persistent
    buffer ``num_dropped`` counts them (not in ``state_dict``: checkpoints keep their layout).

    Examples:
        >>> stats = RunningMeanStd((3,))
        >>> stats.update(torch.randn(1000, 3) * 2 + 1)
        >>> bool(((stats.mean - 1).abs() < 0.3).all())
        True
        >>> stats.update(torch.tensor([[float("nan"), 0.0, 0.0], [float("inf"), 1.0, 1.0]]))
        >>> int(stats.num_dropped), bool(stats.mean.isfinite().all())
        (2, True)
    """

    def __init__(self, shape: tuple[int, ...] | torch.Size = (), epsilon: float = 1e-4):
        super().__init__()
        shape = torch.Size(shape)
        self.register_buffer("mean", torch.zeros(shape))
        self.register_buffer("var", torch.ones(shape))
        self.register_buffer("count", torch.tensor(float(epsilon)))
        self.register_buffer("num_dropped", torch.zeros((), dtype=torch.int64), persistent=False)

    @property
    def std(self) -> torch.Tensor:
        return self.var.clamp_min(1e-8).sqrt()

    @torch.no_grad()
    def update(self, x: torch.Tensor) -> None:
        """Merge the moments of ``x`` ([..., *shape]) into the running ones, in place.

        Written with in-place ops and Python-float count ratios because the observation
        normaliser calls it at every env step (~15-20 µs instead of ~50 µs for 11 dims).
        Rows with a non-finite entry are dropped first (and counted in ``num_dropped``).
        """
        if not self.training:
            return
        mean, var, count = self.mean, self.var, self.count
        x = x.detach().to(mean.dtype).reshape(-1, *mean.shape)
        finite = torch.isfinite(x)
        if not bool(finite.all()):
            rows = finite.reshape(x.shape[0], -1).all(-1)
            self.num_dropped += x.shape[0] - int(rows.sum())
            x = x[rows]
        n = x.shape[0]
        if n == 0:
            return
        c = float(count)
        total = c + n
        if n == 1:
            delta = x[0] - mean
            var.mul_(c / total).addcmul_(delta, delta, value=c / (total * total))
            mean.add_(delta, alpha=1.0 / total)
        else:
            batch_var, batch_mean = torch.var_mean(x, 0, correction=0)
            delta = batch_mean - mean
            var.mul_(c / total).add_(batch_var, alpha=n / total)
            var.addcmul_(delta, delta, value=c * n / (total * total))
            mean.add_(delta, alpha=n / total)
        count.fill_(total)

    def normalize(self, x: torch.Tensor, clip: float | None = None) -> torch.Tensor:
        out = (x - self.mean) / self.std
        if clip is not None:
            out = out.clamp(-clip, clip)
        return out
