"""RunningMeanStd: chunked updates agree with the moments of the whole stream."""
import torch

from curiosity_rl.modules import RunningMeanStd


def test_chunked_updates_match_whole_stream_moments():
    g = torch.Generator().manual_seed(0)
    data = torch.randn(1000, 3, generator=g, dtype=torch.float64) * torch.tensor([1.0, 5.0, 0.1]) + 3
    stats = RunningMeanStd((3,), epsilon=1e-12).double()
    i = 0
    for size in [1, 1, 7, 100, 1, 391, 499]:  # single samples take their own code path
        stats.update(data[i : i + size])
        i += size
    assert i == 1000
    assert torch.allclose(stats.mean, data.mean(0), atol=1e-9)
    assert torch.allclose(stats.var, data.var(0, unbiased=False), rtol=1e-8)
    assert abs(stats.count.item() - 1000) < 1e-6


def test_eval_mode_freezes_and_state_dict_round_trips():
    stats = RunningMeanStd((2,))
    stats.update(torch.randn(50, 2) + 4)
    stats.eval()
    frozen = {k: v.clone() for k, v in stats.state_dict().items()}
    stats.update(torch.randn(50, 2) * 100)
    assert all(torch.equal(frozen[k], v) for k, v in stats.state_dict().items())
    other = RunningMeanStd((2,))
    other.load_state_dict(stats.state_dict())
    x = torch.randn(4, 2)
    assert torch.equal(other.normalize(x, clip=5.0), stats.normalize(x, clip=5.0))
