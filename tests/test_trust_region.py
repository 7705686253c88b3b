"""Numerical checks of the trust-region math against exact computations on tiny networks."""
import pytest
import torch
from tensordict import TensorDict
from torch.distributions import kl_divergence
from torch.func import functional_call, hessian
from torchrl.data import Bounded, Composite, Unbounded

from curiosity_rl.modules import make_gaussian_actor, make_value_network
from curiosity_rl.objectives import TRPOLoss
from curiosity_rl.objectives.trust_region import (
    conjugate_gradient,
    fisher_vector_product,
    flat_grad,
    get_flat_params,
    importance_weighted_surrogate,
)

OBS_DIM, ACT_DIM = 3, 2


def tiny_actor(dtype=torch.float64, seed=0):
    torch.manual_seed(seed)
    obs_spec = Composite(observation=Unbounded(shape=(OBS_DIM,)))
    actor = make_gaussian_actor(obs_spec, Bounded(-1.0, 1.0, shape=(ACT_DIM,)), hidden_sizes=(4,))
    # a non-trivial mean so the Hessian is not dominated by the log-std block
    with torch.no_grad():
        for p in actor.parameters():
            p.add_(0.3 * torch.randn_like(p))
    critic = make_value_network(obs_spec, hidden_sizes=(4,))
    return actor.to(dtype), critic.to(dtype), obs_spec


def random_batch(actor, n=32, dtype=torch.float64, seed=1):
    g = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        td = actor(TensorDict(observation=torch.randn(n, OBS_DIM, generator=g, dtype=dtype), batch_size=[n]))
    td["advantage"] = torch.randn(n, 1, generator=g, dtype=dtype)
    td["value_target"] = torch.randn(n, 1, generator=g, dtype=dtype)
    return td


def explicit_kl_hessian_and_grad(actor, td):
    """Exact H = ∇² mean KL(π_old||π_θ) and g = ∇ L(θ) at θ_old with torch.func, over the
    flat parameter vector."""
    names = [n for n, _ in actor.named_parameters()]
    shapes = [p.shape for _, p in actor.named_parameters()]
    theta0 = get_flat_params(list(actor.parameters()))
    obs = td.select("observation")
    with torch.no_grad():
        old = actor.get_dist(obs.clone())

    def unflatten(theta):
        out, i = {}, 0
        for n, s in zip(names, shapes):
            k = s.numel()
            out[n] = theta[i : i + k].view(s)
            i += k
        return out

    def dist_at(theta):
        # ProbabilisticActor: module[0] is the TensorDictModule holding GaussianPolicyNet
        net = actor.module[0].module
        prefix = "module.0.module."
        params = {k[len(prefix):]: v for k, v in unflatten(theta).items()}
        loc, scale = functional_call(net, params, (td["observation"],))
        return type(old)(loc, scale)

    def mean_kl(theta):
        return kl_divergence(old, dist_at(theta)).mean()

    adv = td["advantage"].squeeze(-1)
    adv = (adv - adv.mean()) / adv.std()

    def surrogate(theta):
        lp = dist_at(theta).log_prob(td["action"])
        return ((lp - td["action_log_prob"]).exp() * adv).mean()

    H = hessian(mean_kl)(theta0)
    g = torch.func.grad(surrogate)(theta0)
    return H, g, theta0


def test_conjugate_gradient_solves_random_spd_systems():
    g = torch.Generator().manual_seed(0)
    for n in (5, 20, 50):
        m = torch.randn(n, n, generator=g, dtype=torch.float64)
        a = m @ m.T + 0.5 * torch.eye(n, dtype=torch.float64)
        b = torch.randn(n, generator=g, dtype=torch.float64)
        x = conjugate_gradient(lambda v, a=a: a @ v, b, iters=4 * n, residual_tol=1e-30)
        assert (a @ x - b).norm() / b.norm() < 1e-6


def test_conjugate_gradient_stops_on_zero_rhs():
    a = torch.eye(3)
    assert torch.equal(conjugate_gradient(lambda v: a @ v, torch.zeros(3)), torch.zeros(3))


def test_fisher_vector_product_equals_explicit_kl_hessian():
    actor, _, _ = tiny_actor()
    td = random_batch(actor)
    H, _, _ = explicit_kl_hessian_and_grad(actor, td)
    params = list(actor.parameters())
    with torch.no_grad():
        old = actor.get_dist(td.select("observation"))
    damping = 0.1
    fvp = fisher_vector_product(
        lambda: kl_divergence(old, actor.get_dist(td.select("observation"))).mean(), params, damping
    )
    g = torch.Generator().manual_seed(3)
    for _ in range(5):
        v = torch.randn(H.shape[0], generator=g, dtype=torch.float64)
        expected = H @ v + damping * v
        assert torch.allclose(fvp(v), expected, atol=1e-5, rtol=1e-5)
    # H of a KL at its minimum is positive semi-definite
    assert torch.linalg.eigvalsh(H).min() > -1e-8


def test_surrogate_gradient_is_policy_gradient_at_old_policy():
    """At θ = θ_old the ratio is 1 and ∇L = mean[Â ∇log π] (Algorithm 1 line 7)."""
    actor, _, _ = tiny_actor()
    td = random_batch(actor)
    params = list(actor.parameters())
    adv = td["advantage"].squeeze(-1)
    dist = actor.get_dist(td.select("observation"))
    lp = dist.log_prob(td["action"])
    g_surrogate = flat_grad(importance_weighted_surrogate(lp, td["action_log_prob"], adv), params, retain_graph=True)
    g_pg = flat_grad((lp * adv).mean(), params)
    assert torch.allclose(g_surrogate, g_pg, atol=1e-10)


def test_step_respects_kl_improves_and_follows_natural_gradient():
    actor, critic, _ = tiny_actor()
    td = random_batch(actor)
    H, g, theta0 = explicit_kl_hessian_and_grad(actor, td)
    n_params = theta0.numel()
    damping, max_kl = 0.1, 0.01
    loss = TRPOLoss(actor, critic, max_kl=max_kl, cg_iters=n_params, cg_damping=damping)
    with torch.no_grad():
        old = actor.get_dist(td.select("observation"))
    surrogate_before = -loss(td)["loss_objective"].item()

    info = loss.trust_region_step(td)

    assert info["accepted"].item()
    theta1 = get_flat_params(list(actor.parameters()))
    with torch.no_grad():
        kl = kl_divergence(old, actor.get_dist(td.select("observation"))).mean().item()
    assert kl <= max_kl + 1e-9
    assert abs(kl - info["kl"].item()) < 1e-6
    surrogate_after = -loss(td)["loss_objective"].item()
    assert surrogate_after > surrogate_before
    assert abs((surrogate_after - surrogate_before) - info["surrogate_improvement"].item()) < 1e-6

    exact = torch.linalg.solve(H + damping * torch.eye(n_params, dtype=H.dtype), g)
    delta = theta1 - theta0
    cosine = (delta @ exact) / (delta.norm() * exact.norm())
    assert cosine > 0.99
    # the full step's length is sqrt(2δ / xᵀ(H+λI)x)·x, shrunk by α^j
    full = torch.sqrt(2 * max_kl / (exact @ (H + damping * torch.eye(n_params, dtype=H.dtype)) @ exact)) * exact
    fraction = loss.backtrack_coef ** info["line_search_steps"].item()
    assert (delta - fraction * full).norm() / full.norm() < 1e-3  # CG stops at residual 1e-10
    assert abs(info["step_norm"].item() - delta.norm().item()) < 1e-6


def _overshooting_batch(actor):
    """One state whose action sits just beside the mean with a positive advantage: any
    step that the (huge) trust region allows overshoots the action and lowers its density."""
    with torch.no_grad():
        td = actor(TensorDict(observation=torch.zeros(1, OBS_DIM, dtype=torch.float64), batch_size=[1]))
        td["action"] = td["loc"] + 0.05 * td["scale"]
        td["action_log_prob"] = actor.get_dist(td.select("observation")).log_prob(td["action"])
    td["advantage"] = torch.ones(1, 1, dtype=torch.float64)
    td["value_target"] = torch.zeros(1, 1, dtype=torch.float64)
    return td


def test_rejected_step_restores_parameters_bit_identical():
    actor, critic, _ = tiny_actor()
    td = _overshooting_batch(actor)
    loss = TRPOLoss(actor, critic, max_kl=1e4, max_backtracks=3, normalize_advantage=False)
    before = [p.detach().clone() for p in actor.parameters()]
    # precondition of the test: every fraction the line search tries is worse
    params = list(actor.parameters())
    theta0 = get_flat_params(params)
    info = loss.trust_region_step(td)
    assert not info["accepted"].item()
    assert info["line_search_steps"].item() == 4
    assert info["kl"].item() == 0.0 and info["step_norm"].item() == 0.0
    for p, q in zip(actor.parameters(), before):
        assert torch.equal(p, q)
    assert torch.equal(get_flat_params(params), theta0)


def test_non_finite_advantages_never_reach_the_weights():
    actor, critic, _ = tiny_actor()
    td = random_batch(actor)
    td["advantage"][0] = float("nan")
    loss = TRPOLoss(actor, critic, normalize_advantage=False)
    before = get_flat_params(list(actor.parameters()))
    info = loss.trust_region_step(td)
    assert not info["accepted"].item()
    assert info["rejected_non_finite"].item()
    assert torch.equal(get_flat_params(list(actor.parameters())), before)


def test_truncated_importance_ratio_caps_weights():
    lp = torch.tensor([0.0, 2.0, -1.0], requires_grad=True)
    behavior = torch.zeros(3)
    adv = torch.ones(3)
    value = importance_weighted_surrogate(lp, behavior, adv, is_clip=1.5)
    expected = torch.tensor([1.0, 1.5, torch.exp(torch.tensor(-1.0)).item()]).mean()
    assert torch.allclose(value, expected)
    (grad,) = torch.autograd.grad(value, lp)
    # truncated samples keep c · ∇log π, untruncated ones ρ · ∇log π
    assert torch.allclose(grad, torch.tensor([1.0, 1.5, torch.exp(torch.tensor(-1.0)).item()]) / 3)


@pytest.mark.parametrize("fraction", [0.5])
def test_fvp_subsample_still_respects_trust_region(fraction):
    actor, critic, _ = tiny_actor()
    td = random_batch(actor, n=64)
    with torch.no_grad():
        old = actor.get_dist(td.select("observation"))
    loss = TRPOLoss(actor, critic, max_kl=0.01, fvp_subsample=fraction)
    info = loss.trust_region_step(td)
    assert info["accepted"].item()
    with torch.no_grad():
        kl = kl_divergence(old, actor.get_dist(td.select("observation"))).mean().item()
    assert kl <= 0.01 + 1e-9
