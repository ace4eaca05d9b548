import pytest
import torch

from pierguard.heuristic.network import HeuristicNet, NetworkConfig, build_network


def test_output_matches_input_grid():
    net = build_network(grid=16, base_channels=4).eval()
    e = torch.zeros(2, 1, 16, 16, 16)
    assert net(e, e).shape == (2, 1, 16, 16, 16)


def test_default_size_and_attention_stages():
    net = HeuristicNet()
    assert sum(p.numel() for p in net.parameters()) == 230_947
    assert sorted(net.attend) == ["4", "8"]


@pytest.mark.parametrize("kwargs", [{"grid": 12}, {"base_channels": 1}, {"attention_strides": (3,)}])
def test_bad_configs(kwargs):
    with pytest.raises(ValueError):
        NetworkConfig(**kwargs)


def test_encoders_see_their_own_input():
    torch.manual_seed(0)
    net = build_network(grid=16, base_channels=4).eval()
    zero, one = torch.zeros(1, 1, 16, 16, 16), torch.ones(1, 1, 16, 16, 16)
    base = net(zero, zero)
    assert not torch.allclose(net(one, zero), base) and not torch.allclose(net(zero, one), base)
