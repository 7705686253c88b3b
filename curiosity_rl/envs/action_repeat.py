"""Action repeat: each policy action is applied for ``k`` simulator steps (a gymnasium wrapper).

``env.action_repeat = k > 1`` (the dm-control benchmarks' action repeat) wraps every
simulator copy in :class:`ActionRepeat`. TorchRL's ``FrameSkipTransform`` cannot stop early
when the episode ends inside the repeat: it would step a finished copy of a batched env.
"""
from __future__ import annotations

import gymnasium

__all__ = ["ActionRepeat", "repeated"]


class ActionRepeat(gymnasium.Wrapper):
    """Gymnasium wrapper: each ``step(action)`` runs ``repeat`` simulator steps with ``action``.

    The returned reward is the sum of the ``repeat`` rewards, the observation and info are the
    last step's, and the repeat stops at the first step that terminates or truncates the
    episode (so a time limit of ``T`` simulator steps still ends the episode at step ``T``).
    With ``repeat = 1`` it is the identity.

    Examples:
        >>> env = ActionRepeat(gymnasium.make("Pendulum-v1"), repeat=4)  # a 200-step time limit
        >>> _ = env.reset(seed=0)
        >>> truncated = [env.step(env.action_space.sample())[3] for _ in range(50)]
        >>> truncated.index(True) + 1  # 50 policy steps = 200 simulator steps
        50
    """

    def __init__(self, env, repeat: int):
        if int(repeat) < 1:
            raise ValueError(f"action repeat must be >= 1, got {repeat}")
        super().__init__(env)
        self.repeat = int(repeat)

    def step(self, action):
        total = 0.0
        for _ in range(self.repeat):
            obs, reward, terminated, truncated, info = self.env.step(action)
            total += float(reward)
            if terminated or truncated:
                break
        return obs, total, terminated, truncated, info


def repeated(make_one, action_repeat: int):
    """``make_one()``, wrapped in :class:`ActionRepeat` when ``action_repeat > 1`` (with 1 the
    wrapper would only add a Python call to every simulator step)."""
    env = make_one()
    return env if action_repeat == 1 else ActionRepeat(env, action_repeat)
