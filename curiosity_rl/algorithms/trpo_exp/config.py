"""The ``novelty`` config group: the novelty model and its bonus, shared by TRPO-EXP and Dual TRPO."""
from __future__ import annotations

from dataclasses import dataclass

from curiosity_rl.config_fields import option as _f
from curiosity_rl.errors import ConfigError

__all__ = ["NoveltyConfig"]


@dataclass
class NoveltyConfig:
    """Novelty (curiosity) bonus of trpo_exp / dual_trpo: prediction error of a learned model, or a visit count."""

    model: str = _f("rnd", "novelty model: 'ae' (autoencoder reconstruction), 'rnd' (random network "
                    "distillation) or 'simhash' (count bonus 1/sqrt(n) of a SimHash code, Tang et al. 2017; it "
                    "counts every batch, so lr, update_epochs, update_fraction and the network sizes do not apply)",
                    choices=("ae", "rnd", "simhash"))
    simhash_bits: int = _f(32, "with model simhash: code length k of the SimHash sgn(A g(s)), the granularity "
                           "(more bits, finer cells); codes beyond 20 bits share a table of 2^20 counters",
                           ge=1, le=1024)
    features: list[int] | None = _f(None, "indices of the observation features the novelty model sees "
                                    "(curiosity_rl.modules.ObservationFeatures); null = all. E.g. a Sparse<Task>-v5's "
                                    "torso x is feature 0: leave it out and the bonus stops paying for new x", ge=0)
    beta: float = _f(1.0, "weight of the intrinsic reward added to the extrinsic one (>= 0)", ge=0)
    normalization: str = _f("reward_std", "intrinsic reward scaling: none, by running reward std, "
                            "or by running std of the discounted intrinsic return",
                            choices=("none", "reward_std", "return_std"))
    hidden_sizes: list[int] = _f([64, 64], "hidden layer widths of the novelty networks", ge=1)
    embedding_dim: int = _f(64, "output (embedding / bottleneck) size of the novelty networks", ge=1)
    lr: float = _f(1e-4, "Adam learning rate of the novelty model", gt=0)
    update_every: int = _f(1, "train the novelty model every this many iterations (>= 1; 1 with model simhash)",
                           ge=1)
    update_epochs: int = _f(1, "novelty-model epochs per update", ge=1)
    update_fraction: float = _f(0.25, "fraction of the batch used per novelty update, in (0, 1]",
                                gt=0, le=1)
    gamma: float = _f(0.99, "discount of the intrinsic return (return_std normalisation and the "
                      "intrinsic critic), in (0, 1]", gt=0, le=1)
    intrinsic_critic: bool = _f(False, "give the intrinsic reward its own critic and advantage stream, "
                                "A = A_ext + beta*A_int (Burda et al.), instead of one critic on r + beta*r_int")
    episodic: bool = _f(False, "with intrinsic_critic: intrinsic returns stop at episode ends "
                        "(false = non-episodic, Burda et al.)")
    warmup_frames: int = _f(0, "random-policy frames run before training to initialise the observation "
                            "statistics (env normaliser and novelty model); not counted in total_frames", ge=0)
    scale_with_reward: bool = _f(True, "with env.normalize_reward: divide the bonus by the extrinsic reward's "
                                 "running scale too, so beta weighs it against the raw extrinsic reward and "
                                 "(r + beta*r_int) / sigma_R is optimised; false = the bonus added to the scaled "
                                 "reward unscaled (about sigma_R, ~100 on MuJoCo, times the weight)")

    def check(self, cfg) -> None:
        """A count model counts every collected batch (Tang et al. 2017, Algorithm 1); the selected
        features are distinct (their range is checked against the observation when the model is built)."""
        if self.features is not None and (not self.features or len(set(self.features)) != len(self.features)):
            raise ConfigError(f"novelty.features: must be distinct feature indices, at least one, got {self.features}")
        if self.model == "simhash" and self.update_every != 1:
            raise ConfigError(f"novelty.update_every: must be 1 with novelty.model=simhash (the counts take every "
                              f"batch), got {self.update_every}")
