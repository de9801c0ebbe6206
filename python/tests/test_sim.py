import json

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
    # Staying on in the firmness test is a bifurcation near the threshold (single μ flip with the
    # solver's operation order); the robust claim, as in the C++ test: with the rim pulled 8.5 cm
    # down (the default), at least two of μ = 0.7, 0.8, 0.9 succeed.
    outcomes = [hemline.run_cap_on_head(friction=mu)["outcome"] for mu in (0.7, 0.8, 0.9)]
    assert outcomes.count("success") >= 2, outcomes
    assert hemline.run_cap_on_head(grip=0.05)["outcome"] == "early_failure"


def test_workcell_kinect_robot_and_ground_truth():
    w = hemline.Workcell()
    assert w.object_names[:4] == ["nothing", "table", "floor", "robot"]
    c = w.capture(seed=3)
    assert c["depth"].shape == (480, 640) and c["color"].shape == (480, 640, 3)
    assert c["raw"].dtype == np.uint16 and c["raw"].max() == 2047  # some pixels have no data
    valid = np.isfinite(c["depth"])
    assert (c["raw"][~valid] == 2047).all()
    cap = w.object_names.index("cap")
    assert (c["object_id"] == cap).sum() > 2000
    assert c["shadow"].sum() > 0
    accepted, message = w.move_hand("left", [3.0, 0.0, 0.0])
    assert not accepted and "cannot reach" in message
    rim = w.garment_point("cap", "rim")
    accepted, message = w.move_hand("left", rim + np.array([0, 0, 0.1]), orientation=[0, 1, 0], duration=0.5)
    assert accepted, message
    w.settle_motions()
    assert np.allclose(w.hand_pose("left")[:3, 3], rim + [0, 0, 0.1], atol=1e-3)
    # A free-space move ends at the goal too (its path is not a straight line).
    accepted, message = w.move_hand_free("left", rim + np.array([0.05, 0.05, 0.15]), duration=0.5)
    assert accepted, message
    w.settle_motions()
    assert np.allclose(w.hand_pose("left")[:3, 3], rim + [0.05, 0.05, 0.15], atol=1e-3)
    assert not w.move_hand_free("left", [3.0, 0.0, 0.0])[0]
    with pytest.raises(hemline.InvalidArgument, match="allowed: left, right"):
        w.set_posture("middle", "grasp")


def test_recorded_cap_pickup_loads_back(tmp_path):
    out = tmp_path / "rec"
    s = hemline.record_sequence(str(out), fps=3, preview_every=0)
    assert s["frames"] >= 18 and s["events"] == []
    seq = hemline.SequenceReader(str(out))
    assert len(seq) == s["frames"]
    last = seq[len(seq) - 1]
    meta = json.loads(seq.meta_json(len(seq) - 1))
    assert meta["hands"]["left"]["posture"] == "post_grasp"
    assert meta["hands"]["left"]["grasps"][0]["active"]
    rim = [o for o in meta["garments"][0]["openings"] if o["name"] == "rim"][0]
    assert rim["centroid"][2] > 0.25  # lifted by one hand
    assert last.cloud.xyz.shape == (480, 640, 3) or last.cloud.xyz.shape[0] == 480 * 640
