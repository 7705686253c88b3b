"""Clip the action sent to the simulator to the bounds of the env's action spec.

The Gaussian policy (:func:`curiosity_rl.modules.make_gaussian_actor`) samples unbounded
actions, and the batch keeps the sampled action so that its stored log-probability is exact.
This transform clips only the copy of the action that goes into the base env (an inverse
transform), as Stable-Baselines3 and OpenAI Baselines do.
"""
from __future__ import annotations

import torch
from torchrl.envs.transforms import Transform

__all__ = ["ClipActionToSpec"]


class ClipActionToSpec(Transform):
    """Clamp ``action`` to ``[low, high]`` of the parent env's action spec on its way in.

    Args:
        action_key: the action entry (default ``"action"``).

    The bounds are read from the base env's action spec the first time an action passes,
    so the transform can be appended to any ``TransformedEnv`` with a bounded action spec.
    The action spec seen by the policy is unchanged (still bounded), and the rollout keeps
    the unclipped action.

    Examples:
        >>> from torchrl.envs import GymEnv, TransformedEnv
        >>> env = TransformedEnv(GymEnv("Hopper-v5"), ClipActionToSpec())
        >>> td = env.reset()
        >>> td["action"] = torch.full((3,), 5.0)
        >>> out = env.step(td)
        >>> float(out["action"].max())  # the batch keeps the sampled action
        5.0
    """

    def __init__(self, action_key: str = "action"):
        super().__init__(in_keys=[], out_keys=[], in_keys_inv=[action_key], out_keys_inv=[action_key])
        self._low: torch.Tensor | None = None
        self._high: torch.Tensor | None = None

    def _bounds(self) -> tuple[torch.Tensor, torch.Tensor]:
        if self._low is None:
            spec = self.parent.full_action_spec[self.in_keys_inv[0]] if self.parent is not None else None
            if spec is None or not hasattr(spec, "space") or not hasattr(spec.space, "low"):
                raise RuntimeError("ClipActionToSpec needs a parent env with a bounded action spec")
            self._low, self._high = spec.space.low.clone(), spec.space.high.clone()
        return self._low, self._high

    def _inv_apply_transform(self, action: torch.Tensor) -> torch.Tensor:
        low, high = self._bounds()
        return torch.maximum(torch.minimum(action, high.to(action.dtype)), low.to(action.dtype))
