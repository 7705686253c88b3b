"""Evaluation on extrinsic reward: deterministic (the report's protocol) or sampled."""
from __future__ import annotations

import math

import torch
from torchrl.envs import EnvBase
from torchrl.envs.utils import ExplorationType, set_exploration_type

__all__ = ["evaluate", "EVAL_SEED_OFFSET"]

# the evaluation env of a run with seed s is seeded s + EVAL_SEED_OFFSET (in training and in
# scripts/evaluate.py), so evaluation episodes never share the training env's seeds
EVAL_SEED_OFFSET = 1_000_003


@torch.no_grad()
def evaluate(policy, env: EnvBase, episodes: int, max_steps: int = 100_000, *, deterministic: bool = True) -> dict:
    """Run ``episodes`` full episodes with the policy's mean action (``deterministic``) or
    with actions sampled from it, as in training. The two tell apart a policy whose mean
    action fails while its samples succeed (a brittle mean) from one that has lost the task.

    The returns are sums of ``("next", "reward")``, the env's extrinsic reward (a novelty
    bonus is never part of an evaluation env). ``env`` should be a single, separate env
    whose observation normaliser is frozen (:func:`curiosity_rl.envs.make_eval_env`).

    Returns:
        ``{"returns": [...], "mean": float, "std": float, "lengths": [...]}``.
    """
    returns, lengths = [], []
    with set_exploration_type(ExplorationType.DETERMINISTIC if deterministic else ExplorationType.RANDOM):
        for _ in range(episodes):
            rollout = env.rollout(max_steps=max_steps, policy=policy, break_when_any_done=True)
            returns.append(float(rollout["next", "reward"].sum()))
            lengths.append(int(rollout.numel()))
    mean = sum(returns) / len(returns)
    std = math.sqrt(sum((r - mean) ** 2 for r in returns) / len(returns))
    return {"returns": returns, "mean": mean, "std": std, "lengths": lengths}
