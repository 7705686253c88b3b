"""Policy and value networks used with :class:`~curiosity_rl.objectives.TRPOLoss`.

The Gaussian policy follows OpenAI Baselines' ``MlpPolicy`` for TRPO, the report's
baseline (sec. 4.4): a tanh MLP for the mean, a state-independent log standard deviation,
orthogonal initialisation with a small last layer so the initial policy is close to
N(0, exp(init_log_std)²) everywhere.

Actions are sampled from the *unbounded* Gaussian and stored as sampled, so the
log-probability kept in the batch is the exact log-density of the stored action (clipping
inside the policy would make the stored log-probability disagree with the stored action).
The bounds of the action spec are enforced on the way into the simulator by
:class:`~curiosity_rl.transforms.ClipActionToSpec`, which :func:`curiosity_rl.envs.make_env`
installs (the same choice as Stable-Baselines3, which clips only the action sent to the env).
"""
from __future__ import annotations

from typing import Sequence

import torch
from tensordict.nn import InteractionType, TensorDictModule
from torch import nn
from torchrl.modules import IndependentNormal, MLP, ProbabilisticActor, ValueOperator

__all__ = ["GaussianPolicyNet", "make_gaussian_actor", "make_value_network", "ACTIVATIONS"]

ACTIVATIONS: dict[str, type[nn.Module]] = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU}


def _activation(name: str) -> type[nn.Module]:
    try:
        return ACTIVATIONS[name]
    except KeyError:
        raise ValueError(f"activation must be one of {sorted(ACTIVATIONS)}, got {name!r}") from None


def _orthogonal_init(mlp: nn.Module, last_gain: float) -> None:
    linears = [m for m in mlp.modules() if isinstance(m, nn.Linear)]
    for i, layer in enumerate(linears):
        gain = last_gain if i == len(linears) - 1 else 2.0**0.5
        nn.init.orthogonal_(layer.weight, gain=gain)
        nn.init.zeros_(layer.bias)


def _feature_dim(spec, key: str = "observation") -> int:
    if key in spec.keys(True, True):
        spec = spec[key]
    if len(spec.shape) == 0:
        return 1
    return int(spec.shape[-1])


class GaussianPolicyNet(nn.Module):
    """observation ↦ (loc, scale) of a diagonal Gaussian with state-independent scale."""

    def __init__(
        self,
        obs_dim: int,
        action_dim: int,
        hidden_sizes: Sequence[int] = (64, 64),
        activation: str = "tanh",
        init_log_std: float = 0.0,
    ):
        super().__init__()
        self.mean = MLP(
            in_features=obs_dim,
            out_features=action_dim,
            num_cells=list(hidden_sizes),
            activation_class=_activation(activation),
        )
        _orthogonal_init(self.mean, last_gain=0.01)
        self.log_std = nn.Parameter(torch.full((action_dim,), float(init_log_std)))

    def forward(self, observation: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        loc = self.mean(observation)
        return loc, self.log_std.exp().expand_as(loc)


def make_gaussian_actor(
    observation_spec,
    action_spec,
    *,
    hidden_sizes: Sequence[int] = (64, 64),
    activation: str = "tanh",
    init_log_std: float = 0.0,
    observation_key: str = "observation",
) -> ProbabilisticActor:
    """A TorchRL ``ProbabilisticActor`` with a diagonal Gaussian policy.

    Args:
        observation_spec: the env's observation spec (a Composite holding
            ``observation_key``, or the leaf spec itself).
        action_spec: the env's action spec; its last dimension is the action size.
        hidden_sizes: widths of the mean MLP's hidden layers (default 64-64, Baselines).
        activation: ``"tanh"`` (default), ``"relu"`` or ``"elu"``.
        init_log_std: initial log standard deviation, shared by all states.
        observation_key: the observation entry read by the policy.

    The actor writes ``loc``, ``scale``, ``action`` and ``action_log_prob``
    (``return_log_prob=True``). It samples by default; under
    ``set_exploration_type(ExplorationType.DETERMINISTIC)`` the action is the mean.

    Examples:
        >>> from torchrl.data import Bounded, Composite, Unbounded
        >>> obs_spec = Composite(observation=Unbounded(shape=(11,)))
        >>> act_spec = Bounded(-1.0, 1.0, shape=(3,))
        >>> actor = make_gaussian_actor(obs_spec, act_spec)
        >>> from tensordict import TensorDict
        >>> td = actor(TensorDict(observation=torch.zeros(5, 11), batch_size=[5]))
        >>> td["action"].shape, td["action_log_prob"].shape
        (torch.Size([5, 3]), torch.Size([5]))
    """
    obs_dim = _feature_dim(observation_spec, observation_key)
    action_dim = int(action_spec.shape[-1])
    net = GaussianPolicyNet(obs_dim, action_dim, hidden_sizes, activation, init_log_std)
    module = TensorDictModule(net, in_keys=[observation_key], out_keys=["loc", "scale"])
    return ProbabilisticActor(
        module,
        in_keys=["loc", "scale"],
        out_keys=["action"],
        spec=action_spec,
        distribution_class=IndependentNormal,
        return_log_prob=True,
        log_prob_key="action_log_prob",
        # sample unless the caller asks otherwise (evaluation uses
        # set_exploration_type(ExplorationType.DETERMINISTIC) to act with the mean)
        default_interaction_type=InteractionType.RANDOM,
    )


def make_value_network(
    observation_spec,
    *,
    hidden_sizes: Sequence[int] = (64, 64),
    activation: str = "tanh",
    observation_key: str = "observation",
    out_key: str = "state_value",
) -> ValueOperator:
    """A TorchRL ``ValueOperator`` V_φ(s): MLP from the observation to ``state_value``.

    Examples:
        >>> from torchrl.data import Composite, Unbounded
        >>> critic = make_value_network(Composite(observation=Unbounded(shape=(11,))))
        >>> from tensordict import TensorDict
        >>> critic(TensorDict(observation=torch.zeros(5, 11), batch_size=[5]))["state_value"].shape
        torch.Size([5, 1])
    """
    obs_dim = _feature_dim(observation_spec, observation_key)
    mlp = MLP(
        in_features=obs_dim,
        out_features=1,
        num_cells=list(hidden_sizes),
        activation_class=_activation(activation),
    )
    _orthogonal_init(mlp, last_gain=1.0)
    return ValueOperator(mlp, in_keys=[observation_key], out_keys=[out_key])
