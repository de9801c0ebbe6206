"""Spread-garment detection from Python: turning distance, CSS corners, the detector on a
simulated frame, and clear errors."""
import math

import numpy as np
import pytest

import hemline


def test_turning_distance_is_rotation_and_scale_invariant():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    a = 0.7
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    r = hemline.turning_distance(3 * sq @ R.T + 5, sq)
    assert r["distance"] == pytest.approx(0, abs=1e-9)
    rect = np.array([[0, 0], [3, 0], [3, 1], [0, 1]], float)
    assert hemline.turning_distance(rect, sq)["distance"] > 0.1
    with pytest.raises(ValueError, match="N x 2"):
        hemline.turning_distance(np.zeros((4, 3)), sq)


def test_css_corners_of_a_square():
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    c = hemline.css_corners(sq, 0.01)
    assert c.shape == (4, 2)
    for v in sq:
        assert np.min(np.linalg.norm(c - v, axis=1)) < 0.02


def test_detect_spread_on_a_simulated_pants_frame():
    ids = [s["id"] for s in hemline.spread_test_set()]
    assert len(ids) == 72
    w = hemline.spread_test_workcell("pants-size1-pose0-black")
    frame = w.capture(3)["frame"]
    d = hemline.detect_spread(frame, table=(0, 0, 1, 0))
    assert d["status"] == "ok", d.get("message")
    assert d["category"] == "pants"
    truth = {t["name"]: t for t in hemline.spread_truth(w)}
    for o in d["openings"]:
        t = truth[o["name"]]
        mid = (np.array(o["a"]) + np.array(o["b"])) / 2
        assert np.linalg.norm(mid - (t["a"] + t["b"]) / 2) < 0.015
    with pytest.raises(ValueError, match="no scene"):
        hemline.spread_test_workcell("nope")


def test_thinning_graph_and_cycles():
    im = np.zeros((60, 80), np.uint8)
    im[10:50, 10:70] = 1
    im[15:45, 15:65] = 0  # a 5 px thick frame
    t = hemline.zhang_suen_thinning(im)
    assert t.shape == im.shape and t.max() == 1 and (t <= im).all()
    g = hemline.skeleton_graph(t)
    c = hemline.simple_cycles(g["vertex_count"], g["edges"])
    assert c["complete"] and len(c["cycles"]) == 1
    k4 = [(a, b) for a in range(4) for b in range(a + 1, 4)]
    assert len(hemline.simple_cycles(4, k4)["cycles"]) == 7
    with pytest.raises(ValueError, match="outside"):
        hemline.simple_cycles(2, [(0, 5)])


def test_depth_normal_edges_on_a_step():
    cam = hemline.spread_test_workcell("pants-size0-pose0-black").camera
    K = cam.intrinsics
    d = np.ones((K.height, K.width), np.float32)
    d[200:300, 250:400] = 0.9
    e = hemline.depth_normal_edges(d, cam)
    assert e[200:300, 245:255].sum() > 50 and e[100:150, 100:150].sum() == 0
    # With jumps the step's boundary is one pixel wide, on the near side only.
    j = hemline.depth_normal_edges(d, cam, jump_factor=0.02)
    assert j[250, 240:260].tolist() == [0] * 10 + [1] + [0] * 9
    assert e[250, 240:260].sum() > 4
    with pytest.raises(ValueError, match="jump factor"):
        hemline.depth_normal_edges(d, cam, jump_factor=-1)


def _ridge_depth(w=320, h=240):
    """A convex rim ridge (radius 50 px around (110, 120)) 0.8 m from the camera, background 1 m."""
    v, u = np.mgrid[0:h, 0:w]
    r = np.hypot(u - 110, v - 120)
    z = np.where(r < 75, 0.8 + 0.003 * np.abs(r - 50), 1.0)
    return z.astype(np.float32)


def test_detect_held_on_a_ridge_and_its_options():
    cam = hemline.Camera(hemline.Intrinsics.from_fov(320, 240, 57, 43))
    d = hemline.detect_held(_ridge_depth(), cam)
    assert d["status"] == "ok"
    assert len(d["abcm_points"]) >= 10
    assert all(abs(p[2] - 0.8) < 0.02 for p in d["abcm_points"])
    # The candidates say why the selected cycle won.
    sel = d["candidates"][d["selected"]]
    assert sel["length_ok"] and sel["convex_ratio"] == d["convex_ratio"]
    ring = 2 * np.pi * 50 * 0.8 / cam.intrinsics.fx
    tight = hemline.detect_held(_ridge_depth(), cam, expected_length=2 * ring, length_tolerance=0.2)
    assert tight["status"] == "no_match" and not any(c["length_ok"] for c in tight["candidates"])
    assert hemline.detect_held(_ridge_depth(), cam, expected_length=ring,
                               length_weight=1.0)["status"] == "ok"
    with pytest.raises(ValueError, match="length weight"):
        hemline.detect_held(_ridge_depth(), cam, length_weight=-1)
    # The ring faces the camera (off its axis by ~10°): selected up to min_facing 0.95, not at 1.
    assert sel["facing"] > 0.95
    assert hemline.detect_held(_ridge_depth(), cam, min_facing=0.95)["status"] == "ok"
    edge_on = hemline.detect_held(_ridge_depth(), cam, min_facing=1.0)
    assert edge_on["status"] == "no_match" and "facing the camera" in edge_on["message"]
    with pytest.raises(ValueError, match="min facing"):
        hemline.detect_held(_ridge_depth(), cam, min_facing=-0.1)
    assert hemline.detect_held(_ridge_depth(), cam, max_depth=0.75)["status"] == "no_cycle"
    mask = np.zeros((240, 320), np.uint8)
    mask[:, :180] = 1
    assert hemline.detect_held(_ridge_depth(), cam, exclude=mask)["status"] != "ok"
    with pytest.raises(ValueError, match="exclusion mask"):
        hemline.detect_held(_ridge_depth(), cam, exclude=np.zeros((10, 10), np.uint8))



def test_detect_held_extra_edge_settings_and_depth_radius():
    cam = hemline.Camera(hemline.Intrinsics.from_fov(320, 240, 57, 43))
    # A slit 12 px wide (a lip at 0.8 m around a stadium, the inside at 0.9 m): thick edges
    # (normals over 3 px, cosine 0.8) merge its sides; the thesis's 2 px / 0.89 keep it open.
    u, v = np.meshgrid(np.arange(320), np.arange(240))
    r = np.hypot(u - np.clip(u, 100, 220), v - 120)
    slit = np.where(r < 6, 0.9, np.minimum(0.8 + 0.0005 * (r - 6) ** 2, 1.0)).astype(np.float32)
    assert hemline.detect_held(slit, cam, normal_range=3, threshold=0.8)["status"] == "no_cycle"
    both = hemline.detect_held(slit, cam, normal_range=3, threshold=0.8, extra_edges=[(2, 0.89)])
    assert both["status"] == "ok" and both["edge_setting"] == 1
    assert both["candidates"][both["selected"]]["edge_setting"] == 1
    with pytest.raises(ValueError, match="extra_edges\\[0\\]"):
        hemline.detect_held(slit, cam, extra_edges=[(2,)])
    with pytest.raises(ValueError, match="extra edge setting 0"):
        hemline.detect_held(slit, cam, extra_edges=[(2, 1.5)])
    # The 3-D output's depth search: any radius >= 0 on the ridge, which is nearest everywhere.
    d = hemline.detect_held(_ridge_depth(), cam, depth_radius=4)
    assert d["status"] == "ok" and all(abs(p[2] - 0.8) < 0.02 for p in d["abcm_points"])
    with pytest.raises(ValueError, match="depth radius"):
        hemline.detect_held(_ridge_depth(), cam, depth_radius=-2)
    # cycle_depths: a chain over a far surface (1.0 m) beside a lip (0.8 m), 2 px away at its
    # ends, 3 px for u = 20 ... 39 (within 2 px of u = 22 ... 37 only the far surface).
    lip = np.ones((30, 60), np.float32)
    lip[8, :20] = lip[8, 40:] = lip[7, 20:40] = 0.8
    chain = [(u, 10) for u in range(10, 50)]
    p_star = hemline.cycle_depths(lip, chain, 2, 2)
    assert np.all((p_star == 1.0) == [22 <= u < 38 for u, _ in chain])
    assert np.all(hemline.cycle_depths(lip, chain, 2, 4) == np.float32(0.8))
    with pytest.raises(ValueError, match="cycle_depths"):
        hemline.cycle_depths(lip, chain, 3, 2)

def test_initial_grasp_and_boundary_grasp():
    # A tapered flat garment: wide (open) end at +x.
    pts = []
    for s in np.arange(-0.11, 0.11001, 0.005):
        hw = 0.04 + (s + 0.11) / 0.22 * 0.085
        for t in np.arange(-hw, hw + 1e-9, 0.005):
            pts.append((s, t, 0.01))
    g = hemline.initial_grasp(np.array(pts))
    assert g["found"] and g["v1"][0] > 0.99
    assert g["approach"] == pytest.approx([0, 0, -1])
    assert g["pre_grasp"]["position"][2] == pytest.approx(g["position"][2] + 0.05)
    with pytest.raises(ValueError, match="at least 10"):
        hemline.initial_grasp(np.zeros((3, 3)))
    # A rim facing the camera at +x, the robot at -x: the left hand's segment is on +y.
    a = np.linspace(0, 2 * math.pi, 80, endpoint=False)
    rim = np.stack([np.zeros_like(a), 0.08 * np.cos(a), 0.4 + 0.08 * np.sin(a)], axis=1)
    p = hemline.BoundaryGraspPlanner("left", [-0.6, 0, 0.4], [1.0, 0, 0.4])
    b = p.update(rim)
    assert b["found"] and b["frames"] == 1
    assert b["segment"]["length_m"] == pytest.approx(0.05, abs=0.005)
    assert b["approach"] == pytest.approx([-1, 0, 0], abs=1e-6)
    assert p.update(rim)["frames"] == 2
    with pytest.raises(ValueError, match="at least 3"):
        p.update(rim[:2])


def test_held_trial_in_the_workcell():
    t = hemline.held_trial("knit_cap", 3)
    assert t["initial"]["ok"] and t["detection"]["ok"] and t["boundary"]["ok"]
    assert t["success"]
    assert t["detection"]["rim_error_m"] < 0.03
    # every frame of the look, scored; all four agree
    assert t["detection"]["support"] == 4
    assert [f["frame"] for f in t["detection"]["frames"]] == [0, 1, 2, 3]
    assert all(f["ok"] and f["rim_error_m"] < 0.03 for f in t["detection"]["frames"])


def test_held_trial_settings_name_each_garments_choices():
    cap, stocking = hemline.held_trial_settings("knit_cap"), hemline.held_trial_settings("stocking")
    assert cap["kind"] == "knit_cap" and cap["retry_shake_m"] == 0.1 and cap["detect_retries"] == 4
    assert stocking["detect_retries"] == 4 and stocking["retry_shake_m"] == 0.1
    assert stocking["held"]["depth_radius"] == -1 and stocking["held"]["length_tolerance"] == 0.5
    assert cap["held"]["edges"]["threshold"] == stocking["held"]["edges"]["threshold"]
    with pytest.raises(ValueError, match="mitten"):
        hemline.held_trial_settings("mitten")


def test_frame_consensus_trusts_the_loop_most_frames_agree_with():
    a = np.linspace(0, 2 * np.pi, 50, endpoint=False)
    rim = lambda dx: np.stack([dx + 0.08 * np.cos(a), 0.08 * np.sin(a), np.ones_like(a)], axis=1)
    piece = rim(0)[:17]  # a third of the rim, closed by its chord
    assert hemline.loop_disagreement(rim(0), rim(0)) == pytest.approx(0, abs=1e-12)
    assert hemline.loop_disagreement(piece, rim(0)) > 0.04
    c = hemline.frame_consensus([rim(0), rim(0.002), rim(0.001), piece])
    assert c == {"index": 2, "support": 3}
    assert hemline.frame_consensus([rim(0), piece], 0.2) == {"index": 1, "support": 2}
    assert hemline.look_answer([rim(0), rim(0.002), rim(0.001), piece]) == {
        "index": 2, "agreeing": [0, 1, 2]}
    assert hemline.look_answer([rim(0), rim(0.002), rim(0.001), piece], consensus_frames=4) == {
        "index": 3, "agreeing": [3]}
    with pytest.raises(ValueError, match="no loops"):
        hemline.frame_consensus([])
    with pytest.raises(ValueError, match="tolerance"):
        hemline.frame_consensus([rim(0)], 0.0)
    with pytest.raises(ValueError, match="N x 3"):
        hemline.loop_disagreement(rim(0)[:, :2], rim(0))


def test_loop_shape_of_a_facing_and_an_edge_on_circle():
    a = np.linspace(0, 2 * np.pi, 72, endpoint=False)
    ring = np.stack([0.1 * np.cos(a), 0.1 * np.sin(a), np.ones_like(a)], axis=1)
    s = hemline.loop_shape(ring, (0, 0, 0))
    assert s["openness"] == pytest.approx(1) and s["facing"] == pytest.approx(1)
    edge_on = np.stack([0.1 * np.cos(a), np.zeros_like(a), 1 + 0.1 * np.sin(a)], axis=1)
    assert hemline.loop_shape(edge_on, (0, 0, 0))["facing"] == pytest.approx(0, abs=1e-9)
    with pytest.raises(ValueError, match=">= 3 points"):
        hemline.loop_shape(ring[:2], (0, 0, 0))
