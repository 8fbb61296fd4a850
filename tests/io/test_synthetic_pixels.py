"""The target pixels ``python -m cgs.io.synthetic`` prints hit the object, not the table."""

from __future__ import annotations

import numpy as np
import pytest

from cgs.data.objects.builtin import make_builtin
from cgs.io.synthetic import render_tabletop, side_pixel, top_pixel


@pytest.mark.parametrize("seed", [0, 3, 5])
def test_printed_pixels_see_the_object(seed: int) -> None:
    mesh = make_builtin("mug", seed).mesh
    view = render_tabletop(mesh, yaw=-0.5)
    for u, v in (side_pixel(view), top_pixel(view)):
        assert view.object_mask[v, u], (seed, u, v)
        # not at the silhouette's edge either: the 4-neighbourhood sees the object too
        assert view.object_mask[v - 1 : v + 2, u].all() and view.object_mask[v, u - 1 : u + 2].all()
    # The side pixel sees the handle: the far +x side of the mug.
    u, v = side_pixel(view)
    k = view.intrinsics
    z = view.depth[v, u]
    p_cam = np.array([(u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z, 1.0])
    p_obj = np.linalg.inv(view.T_world_obj) @ view.T_world_cam @ p_cam
    assert p_obj[0] > 0.6 * mesh.vertices[:, 0].max()
