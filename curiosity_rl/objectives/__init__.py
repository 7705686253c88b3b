"""Losses: TRPO (and its trust-region math), Dual TRPO, novelty-model training."""
from curiosity_rl.objectives.dual_trpo_loss import DualTRPOLoss
from curiosity_rl.objectives.intrinsic_advantage import IntrinsicAdvantage
from curiosity_rl.objectives.novelty_loss import NoveltyLoss
from curiosity_rl.objectives.trpo_loss import TRPOLoss

__all__ = ["TRPOLoss", "DualTRPOLoss", "NoveltyLoss", "IntrinsicAdvantage"]
