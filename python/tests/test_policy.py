import math

import numpy as np
import pytest

import hemline


def test_cmaes_ask_tell_solves_a_rotated_ellipsoid():
    rng = np.random.default_rng(0)
    q, _ = np.linalg.qr(rng.normal(size=(4, 4)))
    scale = 10.0 ** (3 * np.arange(4) / 3)

    def f(x):
        z = q @ (np.asarray(x) - 1)
        return float(scale @ (z * z))

    es = hemline.Cmaes(np.zeros(4), 1.0, seed=3, target=1e-10)
    while es.stop == hemline.StopReason.none:
        xs = es.ask()
        es.tell([f(x) for x in xs])
    assert es.stop == hemline.StopReason.target
    assert np.allclose(es.best_x, 1, atol=1e-4)


def test_minimize_bounds_and_errors():
    r = hemline.minimize(lambda x: float(np.sum(np.asarray(x) ** 2)), np.full(3, 2.0), 1.0,
                         max_evaluations=5000, target=1e-12)
    assert r["value"] <= 1e-12 and r["stop"] == hemline.StopReason.target
    es = hemline.Cmaes(np.full(2, 1.5), 2.0, bounds=(np.ones(2), np.full(2, 2.0)))
    assert all(((x >= 1) & (x <= 2)).all() for x in es.ask())
    with pytest.raises(ValueError, match="sigma0"):
        hemline.Cmaes(np.zeros(2), 0.0)
    with pytest.raises(ValueError, match="dimension 0"):
        hemline.Cmaes(np.zeros(0), 1.0)
    with pytest.raises(ValueError, match="values for"):
        es.tell([1.0])


def test_surrogate_cmaes_counts_real_evaluations():
    es = hemline.SurrogateCmaes(np.full(3, 2.0), 1.0, preselect=60, k=2)
    n = 0
    for _ in range(30):
        xs = es.ask()
        n += len(xs)
        es.tell([float(np.sum(np.asarray(x) ** 2)) for x in xs])
    assert es.evaluations == n
    assert np.linalg.norm(es.mean) < 0.5


def test_bspline_and_toy_problem():
    b = hemline.UniformBSpline([1.0, 0.5, 0.5, 1.0])
    assert b(0.0) == pytest.approx(1.0) and b(math.pi) == pytest.approx(1.0)
    assert b(math.pi / 2) == pytest.approx((1 + 3 * 0.5 + 3 * 0.5 + 1) / 8)
    centre = [hemline.toy_center(math.pi * i / 29) for i in range(30)]
    assert hemline.toy_episode(centre)["outcome"] == "success"
    assert hemline.toy_episode([1.5] * 6)["outcome"] == "failure_at_release"
    e = hemline.toy_episode([0.2] * 6, c_contact=0.3)
    assert e["outcome"] == "early_failure"
    assert e["value"] == pytest.approx(0.3 * e["phi_mean"] - 0.7 * e["theta_fail"])
    with pytest.raises(ValueError, match="N >= 4"):
        hemline.UniformBSpline([1.0, 2.0, 3.0])


def test_policy_study_panel_resumes(tmp_path):
    a = hemline.policy_study(sessions=4, threads=2, out=tmp_path, panels=["e"])
    journal = (tmp_path / "trials.jsonl").read_text()
    b = hemline.policy_study(sessions=4, threads=1, out=tmp_path, panels=["e"], resume=True)
    assert [v["episodes"] for v in a["variants"]] == [v["episodes"] for v in b["variants"]]
    assert (tmp_path / "trials.jsonl").read_text() == journal  # nothing run again
    with pytest.raises(ValueError, match="another 'variants'"):
        hemline.policy_study(sessions=4, out=tmp_path, panels=["d"], resume=True)
    assert len(a["variants"]) == 4 and len(a["variants"][0]["solved_after"]) == 301


def test_head_frames():
    e = hemline.Ellipsoid(center=[0, 0, 1], a=0.08, b=0.1, c=0.1)
    left, right = hemline.hand_frames(e, math.pi / 2, 0.3)
    assert np.linalg.norm(left["position"] - right["position"]) >= 0.05
    assert abs(np.dot(right["o"], right["p"])) < 1e-12
    path = hemline.head_policy_path(e, [1.2, 0.8, 0.6, 0.7, 0.9, 1.0], samples=20)
    assert path["left"].shape == (20, 3)
    with pytest.raises(ValueError, match="orthonormal"):
        hemline.Ellipsoid(axes=np.diag([1.0, 2.0, 1.0]))
