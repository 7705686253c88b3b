"""One update class per algorithm (:class:`~curiosity_rl.training.updates.base.Agent`
subclasses), each following its algorithm's iteration top to bottom in ``update``."""
from curiosity_rl.training.updates.base import Agent
from curiosity_rl.training.updates.dual_trpo import DualTRPOAgent
from curiosity_rl.training.updates.ppo import PPOAgent
from curiosity_rl.training.updates.trpo import TRPOAgent
from curiosity_rl.training.updates.trpo_exp import TRPOExpAgent

__all__ = ["Agent", "TRPOAgent", "PPOAgent", "TRPOExpAgent", "DualTRPOAgent"]
