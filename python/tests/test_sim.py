import numpy as np
import pytest

import hemline


def test_garments_carry_their_openings():
    for kind, names in [("knit_cap", {"rim"}), ("pants", {"waist", "left_leg", "right_leg"}),
                        ("sweater", {"hem", "neck", "left_sleeve", "right_sleeve"})]:
        g = hemline.make_garment(kind)
        assert set(g["openings"]) == names
        loops = hemline.boundary_loops(g["vertices"], g["triangles"])
        assert len(loops) == len(names)
        assert len(g["skeleton_ends"]) == len(names)
    with pytest.raises(ValueError, match="knit_cap"):
        hemline.make_garment("hat")


def test_cloth_scene_steps_and_grasps():
    g = hemline.make_garment("leg_warmer", spacing=0.03)
    v = g["vertices"] + [0, 0, 0.05]
    c = hemline.Cloth(v, g["triangles"])
    c.add_plane([0, 0, 1], 0.0)
    for _ in range(60):
        r = c.step()
    assert r["finite"] and r["contacts"] > 0
    assert c.positions[:, 2].min() > 0.0
    assert c.grasp([5, 5, 5], 0.02, 1.0) == -1
    top = c.positions[np.argmax(c.positions[:, 1])]
    gid = c.grasp(top, 0.05, 10 * c.total_mass * 9.81)
    assert gid >= 0 and c.grasp_status(gid)["particles"] > 0
    for k in range(60):
        c.move_grasp(gid, top + [0, 0, 0.3 * k / 60])
        c.step()
    assert c.grasp_status(gid)["active"]
    assert c.positions[:, 2].max() > 0.25
    with pytest.raises(ValueError, match="material"):
        hemline.Cloth(v, g["triangles"], material="silk")


def test_cap_on_head_outcomes():
    assert hemline.run_cap_on_head()["outcome"] == "success"
    assert hemline.run_cap_on_head(grip=0.05)["outcome"] == "early_failure"
