"""TorchRL environment transforms of curiosity_rl."""
from curiosity_rl.transforms.action_clip import ClipActionToSpec
from curiosity_rl.transforms.nonfinite import NonFiniteGuard
from curiosity_rl.transforms.novelty import NoveltyRewardTransform
from curiosity_rl.transforms.observation_norm import RunningObservationNorm
from curiosity_rl.transforms.reward_scaling import RunningRewardScale

__all__ = ["NoveltyRewardTransform", "ClipActionToSpec", "RunningObservationNorm", "RunningRewardScale",
           "NonFiniteGuard"]
