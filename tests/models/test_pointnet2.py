"""PointNet++ layers: gathers, shapes, the pre-grouping first layer, shared groupings."""

from __future__ import annotations

import pytest
import torch
from model_testing import SMALL, make_clouds

from cgs.models.components.pointnet2 import PointNet2, SetAbstraction, gather_points


def test_gather_points_matches_indexing() -> None:
    x = torch.randn(3, 10, 4)
    idx = torch.randint(0, 10, (3, 5, 2))
    expected = torch.stack([x[b][idx[b]] for b in range(3)])
    assert torch.equal(gather_points(x, idx), expected)
    shared = idx[:1]
    expected_shared = torch.stack([x[b][shared[0]] for b in range(3)])
    assert torch.equal(gather_points(x, shared), expected_shared)
    with pytest.raises(ValueError, match="leading dimension of 1 or B = 3"):
        gather_points(x, torch.zeros(2, 5, dtype=torch.long))


def _naive_sa(layer: SetAbstraction, xyz: torch.Tensor, feats: torch.Tensor) -> torch.Tensor:
    """The textbook SA computation: group [xyz - center, f], then the whole MLP, then max."""
    g = layer.group(xyz)
    assert g is not None
    centers = gather_points(xyz, g.centers_idx)
    grouped = gather_points(torch.cat([xyz, feats], -1), g.neighbours_idx)
    grouped = torch.cat([grouped[..., :3] - centers[:, :, None], grouped[..., 3:]], -1)
    b, m, k, c = grouped.shape
    h = torch.relu(layer.norms[0](layer.first(grouped.reshape(-1, c))))
    for lin, bn in zip(layer.linears, list(layer.norms)[1:], strict=True):
        h = torch.relu(bn(lin(h)))
    return h.reshape(b, m, k, -1).amax(2)


@pytest.mark.parametrize("c", [0, 1, 5])
def test_set_abstraction_equals_textbook_grouping(c: int) -> None:
    xyz = make_clouds(2, 128)
    feats = torch.randn(2, 128, c)
    layer = SetAbstraction(c, [8, 16], npoint=16, radius=0.03, nsample=8)
    with torch.no_grad():  # non-trivial running statistics for the folded eval path
        for bn in layer.norms:
            bn.running_mean.uniform_(-0.5, 0.5)
            bn.running_var.uniform_(0.5, 2.0)
            bn.weight.uniform_(0.5, 1.5)
            bn.bias.uniform_(-0.2, 0.2)
    for mode in (True, False):
        layer.train(mode)
        new_xyz, out = layer(xyz, feats)
        assert new_xyz.shape == (2, 16, 3) and out.shape == (2, 16, 16)
        torch.testing.assert_close(out, _naive_sa(layer, xyz, feats), rtol=1e-5, atol=1e-5)


def test_group_all_pools_every_point() -> None:
    layer = SetAbstraction(4, [8, 8])
    new_xyz, out = layer(torch.randn(3, 20, 3), torch.randn(3, 20, 4))
    assert new_xyz.shape == (3, 1, 3) and out.shape == (3, 1, 8)


def test_pointnet2_shapes_and_shared_groupings() -> None:
    net = PointNet2(2, **SMALL).eval()
    xyz = make_clouds(1, 256).expand(3, -1, -1)
    feats = torch.randn(3, 256, 2)
    out = net(xyz, feats)
    assert out.shape == (3, net.out_features) == (3, 64)
    shared = net(xyz, feats, net.group(xyz[:1]))
    torch.testing.assert_close(shared, out, rtol=0, atol=0)


def test_default_layout_is_the_reference_table() -> None:
    net = PointNet2(0)
    assert [layer.npoint for layer in net.sa] == [128, 32, None]
    assert [layer.radius for layer in net.sa] == [0.02, 0.04, None]
    assert [layer.nsample for layer in net.sa] == [64, 128, None]
    assert [layer.out_features for layer in net.sa] == [128, 256, 512]
    assert net.out_features == 1024


def test_pointnet2_errors_name_the_input() -> None:
    net = PointNet2(1, **SMALL)
    with pytest.raises(ValueError, match=r"features: expected shape \(2, 64, 1\)"):
        net(make_clouds(2, 64), torch.zeros(2, 64, 3))
    with pytest.raises(ValueError, match="at least 32 points"):
        net(make_clouds(2, 16), torch.zeros(2, 16, 1))
    with pytest.raises(ValueError, match="sa_mlps: expected 3 MLPs"):
        PointNet2(1, sa_mlps=[[8], [8]])
