"""TorchRL environment transforms of curiosity_rl."""
from curiosity_rl.transforms.novelty import NoveltyRewardTransform

__all__ = ["NoveltyRewardTransform"]
