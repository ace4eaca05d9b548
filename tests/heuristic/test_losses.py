import pytest
import torch

from pierguard.heuristic.losses import (
    LOSS_KINDS,
    LOSSES,
    LossConfig,
    bce_loss,
    hausdorff_loss,
    loss,
    path_loss,
    path_weights,
    region_distance,
)


def test_path_weights_rule_at_zero_distance():
    d = torch.tensor([0.0, 0.5, 1.0, 2.0, 10.0])
    assert path_weights(d, 10.0).tolist() == [11.0, 11.0, 11.0, 6.0, 2.0]


def test_path_loss_is_weighted_bce():
    z = torch.tensor([[0.3, -1.2, 2.0]])
    y = torch.tensor([[1.0, 0.0, 0.0]])
    d = torch.tensor([[0.0, 1.0, 5.0]])
    p = torch.sigmoid(z)
    terms = -(y * torch.log(p) + (1 - y) * torch.log(1 - p))
    assert float(bce_loss(z, y)) == pytest.approx(float(terms.mean()), rel=1e-6)
    assert float(path_loss(z, y, d)) == pytest.approx(float((terms * torch.tensor([11.0, 11.0, 3.0])).mean()), rel=1e-6)


def test_region_distance_counts_voxels_to_the_prediction():
    p = torch.zeros(1, 1, 5, 1, 1)
    p[0, 0, 1] = 0.9
    assert region_distance(p)[0, 0, :, 0, 0].tolist() == [1.0, 0.0, 1.0, 2.0, 3.0]
    assert region_distance(torch.zeros(1, 1, 4, 4, 4)).unique().tolist() == [4.0]


def test_hausdorff_loss_zero_when_exact_and_grows_with_distance():
    y = torch.zeros(1, 1, 8, 1, 1)
    y[0, 0, 2] = 1.0
    d = torch.abs(torch.arange(8.0) - 2).view(1, 1, 8, 1, 1)
    exact = torch.where(y > 0, 30.0, -30.0)
    assert float(hausdorff_loss(exact, y, d)) < 1e-10
    near, far = exact.clone(), exact.clone()
    near[0, 0, 3] = 30.0
    far[0, 0, 7] = 30.0
    assert float(hausdorff_loss(far, y, d)) > float(hausdorff_loss(near, y, d)) > 0


def test_total_combines_with_the_paper_coefficients():
    torch.manual_seed(0)
    z, y = torch.randn(2, 1, 4, 4, 4), (torch.rand(2, 1, 4, 4, 4) > 0.7).float()
    d = torch.rand(2, 1, 4, 4, 4) * 3
    expected = 1.0 * path_loss(z, y, d) + 0.1 * hausdorff_loss(z, y, d)
    assert float(loss(z, y, d)) == pytest.approx(float(expected), rel=1e-6)
    assert float(loss(z, y, d, LossConfig("bce"))) == pytest.approx(float(bce_loss(z, y)))
    with pytest.raises(ValueError, match="loss kind"):
        LossConfig("dice")


@pytest.mark.parametrize("kind", list(LOSSES))
def test_every_registered_loss_prefers_the_label(kind):
    torch.manual_seed(0)
    y = (torch.rand(2, 1, 6, 6, 6) > 0.7).float()
    distance = torch.rand(2, 1, 6, 6, 6) * 4
    config = LossConfig(kind=kind)
    right, wrong = loss(8 * (2 * y - 1), y, distance, config), loss(-8 * (2 * y - 1), y, distance, config)
    assert torch.isfinite(right) and 0 <= float(right) < float(wrong)
    assert kind in LOSS_KINDS and tuple(LOSSES) == LOSS_KINDS
