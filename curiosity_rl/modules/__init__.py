"""Networks: the Gaussian policy, the value network, running statistics, novelty models (AE, RND,
SimHash counts, and a model on some observation features), the policy average, Dual TRPO's policy pair."""
from curiosity_rl.modules.actor_critic import GaussianPolicyNet, make_gaussian_actor, make_value_network
from curiosity_rl.modules.novelty import AutoencoderNovelty, NoveltyModel, RNDNovelty
from curiosity_rl.modules.simhash import SimHashNovelty
from curiosity_rl.modules.observation_features import ObservationFeatures
from curiosity_rl.modules.mixed_policy import MixedCollectionPolicy
from curiosity_rl.modules.dual_policy_pair import DualPolicyPair
from curiosity_rl.modules.policy_average import PolicyAverage
from curiosity_rl.modules.running_stats import RunningMeanStd

__all__ = [
    "GaussianPolicyNet",
    "make_gaussian_actor",
    "make_value_network",
    "RunningMeanStd",
    "NoveltyModel",
    "AutoencoderNovelty",
    "RNDNovelty",
    "SimHashNovelty",
    "ObservationFeatures",
    "MixedCollectionPolicy",
    "DualPolicyPair",
    "PolicyAverage",
]
