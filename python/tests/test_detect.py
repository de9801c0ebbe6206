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
