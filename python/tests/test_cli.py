"""The hemline CLI: verbs, --help, --version, exit codes and one-line errors."""
import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

CLI = os.environ.get("HEMLINE_CLI") or str(pathlib.Path(__file__).resolve().parents[2] / "build" / "apps" / "hemline" / "hemline")


def run(*args, check=True):
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"{args}: exit {p.returncode}: {p.stderr}")
    return p


def test_version_and_help_for_every_verb():
    assert run("--version").stdout.startswith("hemline ")
    for verb in ("info", "convert", "demo"):
        assert "Usage" in run(verb, "--help").stdout or "usage" in run(verb, "--help").stdout.lower()


def test_failures_exit_nonzero_with_one_line(tmp_path):
    for args in (("info", tmp_path / "missing.pcd"), ("info", tmp_path), ("convert", "a.xyz", "b.pcd"), ("bogus",)):
        p = run(*args, check=False)
        assert p.returncode != 0
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("hemline: "), p.stderr


def test_convert_pcd_ply_and_info_json(tmp_path):
    d = run("demo", "--data", tmp_path / "none", "--out", tmp_path)  # synthetic scene
    assert (tmp_path / "demo_depth.png").exists() and (tmp_path / "demo_color.png").exists()
    pcd = tmp_path / "demo_scene.pcd"
    run("convert", pcd, tmp_path / "s.ply")
    run("convert", tmp_path / "s.ply", tmp_path / "s2.pcd", "--encoding", "ascii")
    a = json.loads(run("info", pcd, "--json").stdout)
    b = json.loads(run("info", tmp_path / "s2.pcd", "--json").stdout)
    assert a["valid_points"] == b["valid_points"] > 0
    assert (a["width"], a["height"], a["organized"]) == (640, 480, True)
    assert b["encoding"] == "ascii"
    assert "synthetic" in d.stdout


def test_convert_depth_png_with_camera(tmp_path):
    import hemline

    cam = hemline.SyntheticScene.default_camera()
    f = hemline.SyntheticScene.tabletop(0).render_frame(cam)
    hemline.write_depth_png(tmp_path / "d.png", f.depth, hemline.DEPTH_SCALE_TUM)
    hemline.write_camera_json(tmp_path / "cam.json", cam)
    p = run("convert", tmp_path / "d.png", tmp_path / "d.pcd", "--camera", tmp_path / "cam.json", "--depth-scale", "tum", check=False)
    assert p.returncode == 0, p.stderr
    info = json.loads(run("info", tmp_path / "d.pcd", "--json").stdout)
    assert info["valid_points"] == f.cloud.count_valid()
    p = run("convert", tmp_path / "d.png", tmp_path / "d.pcd", check=False)
    assert p.returncode != 0 and "needs --camera" in p.stderr
    assert json.loads(run("info", tmp_path / "d.png", "--json").stdout)["valid_pixels"] == f.cloud.count_valid()


def test_demo_on_real_data(tmp_path, data_dir):
    p = run("demo", "--data", data_dir, "--out", tmp_path)
    assert "real Kinect scene" in p.stdout and "valid_points: 271575" in p.stdout
    s = json.loads((tmp_path / "demo_summary.json").read_text())
    assert s["valid_points"] == 271575


def test_info_sequence(tmp_path):
    import hemline

    cam = hemline.SyntheticScene.default_camera()
    w = hemline.SequenceWriter(tmp_path / "seq", cam)
    w.append(hemline.SyntheticScene.tabletop(0).render_frame(cam), '{"joints": [1, 2]}')
    s = json.loads(run("info", tmp_path / "seq", "--json").stdout)
    assert s["type"] == "sequence" and s["frames"] == 1 and s["first_frame"]["meta"]["joints"] == [1, 2]


def test_filter_verb_with_primitives_and_urdf(tmp_path):
    import hemline

    root = pathlib.Path(__file__).resolve().parents[2]
    run("demo", "--data", tmp_path / "none", "--out", tmp_path)
    (tmp_path / "p.json").write_text('{"primitives": [{"type": "box", "description": "workspace", '
                                     '"position": [0, 0, 0.2], "extents": [1.2, 1.2, 0.4]}, '
                                     '{"type": "box", "description": "tabletop", "position": [0, 0, 0], "extents": [1.2, 1.2, 0.01]}]}')
    p = run("filter", "--config", root / "data" / "filter" / "example1.xml", "--primitives", tmp_path / "p.json",
            "--urdf", root / "data" / "robot" / "bimanual.urdf", "--joints", root / "data" / "robot" / "zero_joints.json",
            "--robot-pose", "0,2,0,0,0,0,1", tmp_path / "demo_scene.pcd", tmp_path / "out.pcd",
            "--json", tmp_path / "r.json")
    r = json.loads((tmp_path / "r.json").read_text())
    assert r["primitives"] == 126 and r["unmatched_primitives"] == ["base_c0"]
    assert r["output_points"] == json.loads(run("info", tmp_path / "out.pcd", "--json").stdout)["points"]
    assert 0 < r["output_points"] < r["input_points"]
    bad = run("filter", "--config", root / "data" / "filter" / "example1.xml", tmp_path / "demo_scene.pcd", tmp_path / "o.pcd", check=False)
    assert bad.returncode != 0 and "--primitives and/or --urdf" in bad.stderr


def test_model_experiments_verb(tmp_path):
    p = run("model", "experiments", "--out", tmp_path)
    r = {e["name"]: e for e in json.loads((tmp_path / "experiments.json").read_text())}
    assert abs(r["fig5.3b_writhe"]["writhe"][1] - 0.5) < 0.01
    for n in r:
        assert (tmp_path / f"{n}.svg").read_text().startswith("<svg") and (tmp_path / f"{n}.png").exists()
    assert "fig5.2_smoothness" in p.stdout


def test_policy_study_writes_panels_and_resumes(tmp_path):
    out = tmp_path / "study"
    p = run("policy", "study", "--sessions", "3", "--threads", "2", "--out", out)
    assert "findings of thesis 6.3.2" in p.stdout
    for panel in "abcdef":
        assert (out / f"figure_6_8_{panel}.png").stat().st_size > 0
        assert (out / f"figure_6_8_{panel}.svg").stat().st_size > 0
    study = json.loads((out / "study.json").read_text())
    assert len(study["findings"]) == 7 and len(study["variants"]) == 31
    rows = (out / "sessions.csv").read_text().splitlines()
    assert len(rows) == 1 + 26 * 3  # the header + one per distinct setting and session
    journal = (out / "trials.jsonl").read_text()
    run("policy", "study", "--sessions", "3", "--threads", "1", "--out", out, "--resume")
    assert (out / "sessions.csv").read_text().splitlines() == rows
    assert (out / "trials.jsonl").read_text() == journal  # resumed, nothing recomputed


def test_policy_pipe_speaks_the_benchmark_protocol():
    msg = "INIT 2 5 1000 0\nX0 1 1\nSIGMA0 0.5\n" + "".join(
        "TELL " + " ".join(["1.0"] * 6) + "\n" for _ in range(3)) + "STOP\n"
    p = subprocess.run([CLI, "policy", "pipe"], input=msg, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[0] == "ASK 6" and len(lines[1].split()) == 2
    assert lines[-1].startswith("STAT 3 ")
    bad = subprocess.run([CLI, "policy", "pipe"], input="HELLO\n", capture_output=True, text=True)
    assert bad.returncode != 0 and "INIT" in bad.stderr


def test_sim_drop_writes_mesh_picture_and_openings(tmp_path):
    p = run("sim", "drop", "--garment", "leg_warmer", "--seconds", "0.25", "--out", tmp_path)
    assert "2 openings" in p.stdout
    for ext in ("ply", "obj", "png", "json"):
        assert (tmp_path / f"leg_warmer.{ext}").stat().st_size > 0
    j = json.loads((tmp_path / "leg_warmer.json").read_text())
    assert sorted(o["name"] for o in j["openings"]) == ["bottom", "top"]
    assert j["max_strain"] < 0.15
    bad = run("sim", "drop", "--garment", "hat", "--out", tmp_path, check=False)
    assert bad.returncode != 0 and "knit_cap" in bad.stderr


def test_sim_record_writes_a_sequence_that_info_reads(tmp_path):
    out = tmp_path / "rec"
    p = run("sim", "record", "--out", out, "--fps", 2, "--preview-every", 4)
    assert "recorded" in p.stdout and "record: frame" in p.stderr  # progress on the terminal
    info = json.loads(run("info", out, "--json").stdout)
    assert info["frames"] >= 12
    assert (out / "000000_preview.png").exists() and (out / "record.json").exists()
    # An existing recording is not overwritten; --resume continues it.
    p = run("sim", "record", "--out", out, "--fps", 2, check=False)
    assert p.returncode != 0 and "resume" in p.stderr
    bad = tmp_path / "bad.json"
    bad.write_text('{"objects": [{"type": "teapot"}]}')
    p = run("sim", "record", bad, "--out", tmp_path / "x", check=False)
    assert p.returncode != 0 and "teapot" in p.stderr


@pytest.fixture(scope="module")
def spread_sequence(tmp_path_factory):
    """The demo's spread pants, recorded once for the detect tests (2 frames)."""
    root = pathlib.Path(__file__).resolve().parents[2]
    seq = tmp_path_factory.mktemp("spread") / "seq"
    run("sim", "record", root / "data/scenes/spread_pants.json", "--script",
        root / "data/scenes/still.json", "--out", seq)
    return seq


def test_detect_spread_on_a_recorded_frame(tmp_path, spread_sequence):
    seq = spread_sequence
    out = tmp_path / "det"
    p = run("detect", "spread", seq, "--table", "z", "--out", out)
    assert "category pants" in p.stdout
    d = json.loads((out / "detection.json").read_text())
    assert d["status"] == "ok" and d["category"] == "pants"
    assert [o["name"] for o in d["openings"]] == ["left_leg", "right_leg", "waist"]
    for f in ("segmentation.png", "openings.png", "matching.svg", "turning.svg"):
        assert (out / f).stat().st_size > 0
    bad = run("detect", "spread", seq, "--frame", "9", check=False)
    assert bad.returncode != 0 and "out of range" in bad.stderr
    bad = run("detect", "spread", seq, "--table", "0,0,0,1", check=False)
    assert bad.returncode != 0 and "non-zero" in bad.stderr


def test_detect_held_writes_steps_and_says_what_it_found(tmp_path, spread_sequence):
    seq = spread_sequence
    out = tmp_path / "held"
    p = run("detect", "held", seq, "--frame", "1", "--average", "2", "--normal-range", "4",
            "--threshold", "0.8", "--out", out)
    assert p.stdout.startswith("status ")
    d = json.loads((out / "detection.json").read_text())
    assert d["status"] in ("ok", "no_cycle", "no_match") and "cycles" in d
    assert (out / "steps.png").stat().st_size > 0
    bad = run("detect", "held", seq, "--frame", "0", "--average", "2", check=False)
    assert bad.returncode != 0 and "--average" in bad.stderr
    # Two frames, the answer and the boundary grasp for the left hand (when a cycle was found).
    out2 = tmp_path / "held2"
    p = run("detect", "held", seq, "--frame", "1", "--frames", "2", "--normal-range", "4",
            "--threshold", "0.8", "--hand", "left", "--out", out2)
    look = json.loads((out2 / "look.json").read_text())
    assert [f["frame"] for f in look["frames"]] == [0, 1]
    assert look["answer_frame"] in (0, 1)
    n_ok = sum(f["status"] == "ok" for f in look["frames"])
    assert (look["support"] >= 1) == (n_ok > 0) and look["support"] <= n_ok
    assert ("grasp" in look) == (n_ok > 0)
    assert f"{n_ok} of 2 frames found an opening" in p.stdout
    bad = run("detect", "held", seq, "--frame", "1", "--frames", "3", check=False)
    assert bad.returncode != 0 and "--frames 3" in bad.stderr
    bad = run("detect", "held", seq, "--frames", "0", check=False)
    assert bad.returncode != 0 and "--frames 0" in bad.stderr
    bad = run("detect", "held", seq, "--hand", "middle", check=False)
    assert bad.returncode != 0 and "middle" in bad.stderr
    bad = run("detect", "held", seq, "--frame", "1", "--min-facing", "2", check=False)
    assert bad.returncode != 0 and "min facing 2" in bad.stderr
    out3 = tmp_path / "held3"
    run("detect", "held", seq, "--frame", "1", "--normal-range", "3", "--threshold", "0.8",
        "--extra-edges", "2/0.89", "--out", out3)
    d = json.loads((out3 / "detection.json").read_text())
    assert d["edge_setting"] in (0, 1) and all(c["edge_setting"] in (0, 1) for c in d["candidates"])
    for spec, says in (("2", "is not R/T"), ("2/x", "is not R/T"), ("2/0.8/0.1/4", "is not R/T"),
                       ("2/1.5", "edge setting '2/1.5'")):
        bad = run("detect", "held", seq, "--frame", "1", "--extra-edges", spec, check=False)
        assert bad.returncode != 0 and says in bad.stderr, (spec, bad.stderr)
    for flag, value, says in (("--depth-radius", "-3", "depth radius -3"),
                              ("--retry-turn", "100", "retry turn 100"),
                              ("--retry-shake", "-0.1", "retry shake -0.1"),
                              ("--min-facing", "-0.5", "min facing -0.5")):
        bad = run("task", "held", "--trials", "1", flag, value, check=False)
        assert bad.returncode != 0 and says in bad.stderr, (flag, bad.stderr)


def journal(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_task_held_writes_trials_table_figures_and_resumes(tmp_path):
    out = tmp_path / "held"
    p = run("task", "held", "--seed", "3", "--trials", "2", "--threads", "2", "--figures", "1", "--out", out)
    assert "knit_cap: initial" in p.stdout and "Thesis (real robot" in p.stdout
    assert " left" in p.stdout  # progress with an ETA
    res = json.loads((out / "results.json").read_text())["knit_cap"]
    assert res["trials"] == 2 and res["initial_grasp"][1] == 2 and res["errors"] == 0
    assert (out / "table.md").read_text().startswith("| garment |")
    trials = {r["trial"]: r for r in journal(out / "knit_cap" / "trials.jsonl")}
    assert sorted(trials) == [0, 1] and trials[0]["seed"] == 3
    t0 = trials[0]["result"]
    assert t0["seed"] == 3 and t0["success"]  # seed 3: a full success (tests/task)
    assert (out / "knit_cap" / "figures" / "0.png").stat().st_size > 0
    assert (out / "knit_cap" / "figures" / "0_initial.png").stat().st_size > 0
    again = run("task", "held", "--seed", "3", "--trials", "2", "--resume", "--out", out)
    assert again.stdout.count("(kept)") == 2
    record = json.loads((out / "knit_cap" / "settings.json").read_text())
    settings = record["settings"]
    assert record["study"] == "held knit_cap"
    assert settings["kind"] == "knit_cap" and settings["retry_shake_m"] == 0.1
    assert settings["held"]["depth_radius"] == 4 and settings["detect_retries"] == 4
    # --resume keeps only trials of the same settings and seeds, and names what differs.
    for extra, says in ((["--seed", "3", "--retry-shake", "0.05"], "another 'retry_shake_m'"),
                        (["--seed", "3", "--threshold", "0.7"], "another 'held.edges.threshold'"),
                        (["--seed", "3", "--set", "held.min_facing=0.3"], "another 'held.min_facing'"),
                        (["--seed", "4"], "trial 0 was run with seed 3")):
        bad = run("task", "held", "--trials", "2", "--resume", "--out", out, *extra, check=False)
        assert bad.returncode != 0 and says in bad.stderr, (extra, bad.stderr)
    # A damaged record (not a torn last line) is refused, naming the file and line.
    lines = (out / "knit_cap" / "trials.jsonl").read_text().splitlines()
    (out / "knit_cap" / "trials.jsonl").write_text('{"seed": 4,\n' + "\n".join(lines) + "\n")
    bad = run("task", "held", "--seed", "3", "--trials", "2", "--resume", "--out", out, check=False)
    assert bad.returncode != 0 and "trials.jsonl: line 1: not JSON" in bad.stderr
    bad = run("task", "held", "--set", "held.no_such=1", "--trials", "1", "--out", out, check=False)
    assert bad.returncode != 0 and "unknown key 'no_such'" in bad.stderr
    bad = run("task", "held", "--garment", "mitten", "--out", out, check=False)
    assert bad.returncode != 0 and "knit_cap" in bad.stderr


def test_detect_study_resume_refuses_another_study(tmp_path):
    # A kept journal of other detector settings is not joined (it mixed runs once).
    study = tmp_path / "study"
    study.mkdir()
    (study / "settings.json").write_text(json.dumps(
        {"study": "spread", "settings": {"drop_m": 0, "settle_s": 1.5, "detector": {}}}))
    (study / "trials.jsonl").write_text('{"trial": 0, "seed": 1, "result": {}}\n')
    bad = run("detect", "study", "--resume", "--figures", "0", "--max-distance", "0.5", "--out", study,
              check=False)
    assert bad.returncode != 0 and "settings.json: the kept trials were run with another" in bad.stderr