"""The head module's fit (thesis 6.2.1): Python twins and the `hemline head` verbs."""
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import hemline

CLI = os.environ.get("HEMLINE_CLI") or str(pathlib.Path(__file__).resolve().parents[2] / "build" / "apps" / "hemline" / "hemline")


def run(*args, check=True, env=None):
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, env=env)
    if check and p.returncode != 0:
        raise AssertionError(f"{args}: exit {p.returncode}: {p.stderr}")
    return p


def test_point_ellipsoid_distance_agrees_with_dense_sampling():
    e = hemline.Ellipsoid(np.array([0.1, -0.2, 0.3]), np.eye(3), 0.07, 0.1, 0.12)
    rng = np.random.default_rng(5)
    pts = e.center + rng.uniform(-0.2, 0.2, size=(20, 3))
    d, closest = hemline.point_ellipsoid_distance(e, pts)
    t, p = np.meshgrid(np.linspace(0, np.pi, 600), np.linspace(0, 2 * np.pi, 1200), indexing="ij")
    surf = e.center + np.stack([0.07 * np.sin(t) * np.cos(p), 0.1 * np.sin(t) * np.sin(p),
                                0.12 * np.cos(t)], axis=-1).reshape(-1, 3)
    for k in range(len(pts)):
        brute = np.min(np.linalg.norm(surf - pts[k], axis=1))
        assert d[k] <= brute + 1e-12 and d[k] >= brute - 5e-4  # the grid's spacing bounds it
        q = (closest[k] - e.center) / [0.07, 0.1, 0.12]
        assert abs(q @ q - 1) < 1e-12
    with pytest.raises(ValueError, match="N x 3"):
        hemline.point_ellipsoid_distance(e, np.zeros((3, 2)))


def test_fit_head_says_why_it_gives_no_ellipsoid():
    few = hemline.fit_head(np.zeros((20, 3)), [1, 0, 1])
    assert few["status"] == "too_few_points" and not few["ok"] and few["ellipsoid"] is None
    assert "20 head points" in few["reason"]
    rng = np.random.default_rng(1)
    blob = rng.normal(0, 0.05, size=(2000, 3)) + [0, 0, 0.3]
    below = hemline.fit_head(blob, [1, 0, -1])
    assert below["status"] == "view_from_below" and "not above" in below["reason"]
    with pytest.raises(ValueError, match="unknown key 'nose'"):
        hemline.fit_head(blob, [1, 0, 1], options={"nose": 1})
    with pytest.raises(ValueError, match="pixel_m"):
        hemline.fit_head(blob, [1, 0, 1], options={"pixel_m": 0})
    assert hemline.head_fit_options()["generations"] == 30


def test_head_trial_fits_a_real_scan(data_dir):
    r = hemline.head_trial("assistive_female", 10001, shared_data=data_dir)
    assert r["ok"], r["reason"]
    assert r["rmsd_visible_mm"] < 4 and r["nose_error_mm"] < 10
    assert len(r["rmsd_per_generation_mm"]) == 31
    better = hemline.head_trial("assistive_female", 10001, options={"fit_bc": True},
                                shared_data=data_dir)
    assert better["rmsd_visible_mm"] <= r["rmsd_visible_mm"] + 1e-9


def test_head_fit_verb_fails_visibly_on_a_head_without_a_face(tmp_path):
    # The built-in scene's styrofoam head is a bare ellipsoid: no nose to find.
    rec = tmp_path / "rec"
    script = tmp_path / "script.json"
    script.write_text('{"fps": 10, "actions": [{"action": "wait", "duration": 0.1}]}')
    run("sim", "record", "--script", script, "--out", rec)
    p = run("head", "fit", rec, "--box", -0.3, -0.4, 0.2, 0.3, 0.4, 0.6, "--out", tmp_path / "fit",
            check=False)
    assert p.returncode != 0
    fit = json.loads((tmp_path / "fit" / "fit.json").read_text())
    assert fit["status"] in ("no_face", "too_few_points", "implausible_size") and fit["reason"]
    assert (tmp_path / "fit" / "fit.png").exists() and (tmp_path / "fit" / "fit.svg").exists()
    p = run("head", "fit", rec, "--frame", 7, "--out", tmp_path / "fit", check=False)
    assert p.returncode != 0 and "--frame 7" in p.stderr


def test_head_fit_verb_on_a_recorded_scan(tmp_path, data_dir):
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({
        "robot": False, "kinect": {"target": [0, 0, 0.12], "distance": 1.0, "elevation_deg": 45},
        "objects": [{"name": "head", "type": "mesh", "up": "+y", "front": "+z", "yaw_deg": 10,
                     "file": str(data_dir / "assistive-gym-gown-heads" /
                                 "BaseHeadMeshes_v5_male_cropped_reduced_compressed.obj"),
                     "position": [0, 0, 0]}]}))
    script = tmp_path / "script.json"
    script.write_text('{"fps": 10, "actions": [{"action": "wait", "duration": 0.1}]}')
    run("sim", "record", scene, "--script", script, "--out", tmp_path / "rec")
    p = run("head", "fit", tmp_path / "rec", "--out", tmp_path / "fit")
    assert "ellipsoid: a = " in p.stdout
    fit = json.loads((tmp_path / "fit" / "fit.json").read_text())
    assert fit["status"] == "ok" and fit["rmsd_mm"] < 4
    assert abs(fit["yaw_deg"] - 10) < 3  # the face turned 10° from the camera's direction
    assert 60 < 1000 * fit["ellipsoid"]["a_m"] < 110
    # A second camera from behind joins the optimisation of all nine parameters.
    desc = json.loads(scene.read_text())
    desc["kinect"]["azimuth_deg"] = 150
    scene2 = tmp_path / "scene2.json"
    scene2.write_text(json.dumps(desc))
    run("sim", "record", scene2, "--script", script, "--out", tmp_path / "rec2")
    run("head", "fit", tmp_path / "rec", "--other-view", tmp_path / "rec2", "--full",
        "--out", tmp_path / "fit2")
    fit2 = json.loads((tmp_path / "fit2" / "fit.json").read_text())
    assert fit2["status"] == "ok" and fit2["other_views"] == [str(tmp_path / "rec2")]
    assert fit2["upper_points"] > fit["upper_points"] * 1.3


def strip_times(results):
    for t in results["trials"]:
        t.pop("ms", None)
    for s in results["summary"].values():
        s.pop("median_ms", None)
    return results


def test_head_study_verb_writes_table_figures_resumes_and_merges(tmp_path, data_dir):
    out = tmp_path / "study"
    args = ["head", "study", "--heads", "assistive_male", "--placements", 2, "--data", data_dir]
    p = run(*args, "--out", out)
    assert "[2/2]" in p.stdout and "thesis" in p.stdout
    for f in ("results.json", "table.md", "figure_6_4.svg", "figure_6_4.png", "settings.json",
              "trials.jsonl", "figures/assistive_male-10001.png"):
        assert (out / f).exists(), f
    results = json.loads((out / "results.json").read_text())
    assert results["summary"]["assistive_male"]["ok"] == 2
    # Another setting cannot resume into it.
    p = run(*args, "--out", out, "--resume", "--generations", 5, check=False)
    assert p.returncode != 0 and "generations" in p.stderr
    # Two shards merged give the trials of one run.
    for k in (1, 2):
        run(*args, "--out", tmp_path / f"s{k}", "--shard", f"{k}/2", "--figures", 0)
    run("merge", "--out", tmp_path / "merged", tmp_path / "s1", tmp_path / "s2")
    merged = json.loads((tmp_path / "merged" / "results.json").read_text())
    assert strip_times(merged) == strip_times(results)


def test_head_study_twin_runs_a_shard_and_refuses_another_settings_resume(tmp_path, data_dir):
    args = dict(placements=2, heads=["assistive_male"], shared_data=data_dir, shard="2/2")
    a = hemline.head_study(tmp_path / "a", **args)
    assert [t["seed"] for t in a["trials"]] == [10002] and a["summary"]["assistive_male"]["ok"] == 1
    with pytest.raises(ValueError, match="generations"):
        hemline.head_study(tmp_path / "a", resume=True, options={"generations": 5}, **args)
    with pytest.raises(ValueError, match="views = 3"):
        hemline.head_study(tmp_path / "b", views=3, **args)


def test_cap_episode_twin_matches_the_cli_and_refuses_out_of_range_policies(tmp_path):
    # The built-in ellipsoid head (no data needed): a path over the top puts the cap on.
    control = [1.3] * 6
    e = hemline.cap_episode(control, head="ellipsoid", seed=1)
    assert e["result"] in ("perfect", "successful"), e
    out = tmp_path / "ep.json"
    run("policy", "cap-episode", "--head", "ellipsoid", "--control", ",".join(map(str, control)),
        "--seed", 1, "--json", out, "--figure", tmp_path / "ep")
    assert json.loads(out.read_text()) == e
    assert (tmp_path / "ep.png").stat().st_size > 0 and (tmp_path / "ep.svg").stat().st_size > 0
    with pytest.raises(ValueError, match="head-centric limits"):
        hemline.cap_episode([1.7] * 6, head="ellipsoid")
    p = run("policy", "cap-episode", "--head", "ellipsoid", "--control", "1,1,x,1,1,1", check=False)
    assert p.returncode != 0 and "'x' is not a number" in p.stderr
