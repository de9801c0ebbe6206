"""Hostile input, as a careless or malicious user gives it: every case crashed, hung, lied about
success, destroyed a good file or joined what it should refuse before it was fixed. Each one now
exits with a clear error (one line on stderr, naming what and where) or does the right thing.

The CLI is HEMLINE_CLI, the module hemline (PYTHONPATH). Cases that need a full or read-only
filesystem mount a small tmpfs (as root; skipped visibly otherwise).
"""
import json
import math
import os
import pathlib
import signal
import stat
import subprocess
import sys

import numpy as np
import pytest

import hemline

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = os.environ.get("HEMLINE_CLI") or str(ROOT / "build" / "apps" / "hemline" / "hemline")
URDF = ROOT / "data" / "robot" / "bimanual.urdf"


def run(*args, timeout=120, input=None):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          input=input)


def fails_cleanly(p, says):
    """Exit 1 (not a signal), one line on stderr that says `says`."""
    assert p.returncode == 1, (p.returncode, p.stderr)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert says in lines[0], lines[0]


@pytest.fixture
def tmpfs(tmp_path):
    """mount(size, readonly) -> a directory on a tmpfs of that size."""
    mounted = []

    def mount(size="64k", readonly=False):
        d = tmp_path / f"fs{len(mounted)}"
        d.mkdir()
        opts = f"size={size}" + (",ro" if readonly else "")
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", opts, "tmpfs", str(d)],
                           capture_output=True, text=True)
        if r.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here ({r.stderr.strip()})")
        mounted.append(d)
        return d

    yield mount
    for d in mounted:
        subprocess.run(["umount", str(d)], capture_output=True)


def small_cloud(path):
    c = hemline.OrganizedCloud.from_xyz(np.random.default_rng(0).random((4, 5, 3), np.float32))
    hemline.write_pcd(str(path), c, "binary")
    return c


def primitives_json(path, description="workspace"):
    path.write_text(json.dumps({"primitives": [{"type": "box", "description": description,
                                                "position": [0, 0, 0], "extents": [10, 10, 10]}]}))
    return path


def config_xml(path, formula='<group id="W" part="outer"/>', regex="workspace"):
    path.write_text(f'<pointcloudfilter><primitivegroup id="W" regex="{regex}"/>'
                    f"<remove>{formula}</remove></pointcloudfilter>")
    return path


# --- 2. the filter's configuration: bounded work ---------------------------------------------


def test_deeply_nested_formula_is_refused_not_a_crash(tmp_path):
    deep = "<not>" * 50000 + '<group id="W" part="inner"/>' + "</not>" * 50000
    cfg = config_xml(tmp_path / "deep.xml", deep)
    small_cloud(tmp_path / "in.pcd")
    p = run("filter", "--config", cfg, "--primitives", primitives_json(tmp_path / "p.json"),
            tmp_path / "in.pcd", tmp_path / "out.pcd", timeout=30)
    fails_cleanly(p, "formulas nest deeper than 64 levels")


def test_regexes_run_in_linear_time(tmp_path):
    small_cloud(tmp_path / "in.pcd")
    # ".*" against a 50 000-character description (a stack overflow in std::regex before)
    prims = primitives_json(tmp_path / "p.json", "x" * 50000)
    cfg = config_xml(tmp_path / "c.xml", regex=".*")
    p = run("filter", "--config", cfg, "--primitives", prims, tmp_path / "in.pcd",
            tmp_path / "out.pcd", timeout=30)
    assert p.returncode == 0, p.stderr
    # (a|aa)*c on 60 characters: exponential backtracking before, instant now
    prims = primitives_json(tmp_path / "q.json", "a" * 60)
    cfg = config_xml(tmp_path / "d.xml", regex="(a|aa)*c")
    p = run("filter", "--config", cfg, "--primitives", prims, tmp_path / "in.pcd",
            tmp_path / "out.pcd", timeout=10)
    assert p.returncode == 0, p.stderr


# --- 3. task held: options that pass the CLI but failed in a worker (SIGABRT before) ----------


@pytest.mark.parametrize("args,says", [
    (("--camera-distance", "0"), "camera distance 0 m must be > 0"),
    (("--camera-distance", "nan"), "camera distance nan m must be > 0"),
    (("--camera-elevation", "90"), "camera elevation 90 must lie in (-90, 90)"),
    (("--cloth-contact", "["), "cloth_contact: regex \"[\" is invalid"),
])
def test_task_held_bad_options_are_errors_not_aborts(tmp_path, args, says):
    p = run("task", "held", "--trials", "1", "--out", tmp_path / "held", *args)
    fails_cleanly(p, says)


def test_task_held_resume_refuses_a_kept_trial_without_its_stages(tmp_path):
    out = tmp_path / "held"
    p = run("task", "held", "--trials", "1", "--seed", "3", "--figures", "0", "--retries", "0",
            "--out", out, timeout=300)
    assert p.returncode == 0, p.stderr
    journal = out / "knit_cap" / "trials.jsonl"
    rec = json.loads(journal.read_text())
    del rec["result"]["initial"]
    journal.write_text(json.dumps(rec) + "\n")
    p = run("task", "held", "--trials", "1", "--seed", "3", "--figures", "0", "--retries", "0",
            "--resume", "--out", out)
    fails_cleanly(p, "the kept trial 0 is not a result of this study")


def test_a_picture_that_cannot_be_written_keeps_the_trial(tmp_path):
    out = tmp_path / "held"
    (out / "knit_cap").mkdir(parents=True)
    (out / "knit_cap" / "figures").write_text("a file where the directory would go")
    p = run("task", "held", "--trials", "1", "--seed", "3", "--figures", "1", "--retries", "0",
            "--out", out, timeout=300)
    assert p.returncode == 1 and "pictures could not be written" in p.stderr
    assert "trial 0" in p.stderr
    trials = (out / "knit_cap" / "trials.jsonl").read_text().splitlines()
    assert len(trials) == 1 and "result" in json.loads(trials[0])  # the trial is not lost
    assert json.loads((out / "results.json").read_text())["knit_cap"]["trials"] == 1


# --- 4, 5, 9. writes that never lie, never destroy --------------------------------------------


def test_writes_into_a_missing_directory_fail(tmp_path):
    small_cloud(tmp_path / "in.pcd")
    p = run("filter", "--config", config_xml(tmp_path / "c.xml"), "--primitives",
            primitives_json(tmp_path / "p.json"), tmp_path / "in.pcd", tmp_path / "out.pcd",
            "--json", tmp_path / "no" / "such" / "r.json")
    fails_cleanly(p, "r.json: the directory")
    assert not (tmp_path / "out.pcd").exists()  # nothing written before the check
    p = run("sim", "cap", "--json", tmp_path / "no" / "cap.json", timeout=60)
    fails_cleanly(p, "cap.json: the directory")


def test_a_full_disk_fails_and_keeps_the_good_file(tmp_path, tmpfs):
    d = tmpfs("64k")
    small_cloud(tmp_path / "in.pcd")
    good = d / "r.json"
    good.write_text('{"good": true}\n')
    big = tmp_path / "big.pcd"
    rng = np.random.default_rng(3)
    c = hemline.OrganizedCloud.from_xyz(rng.random((200, 200, 3), np.float32))  # incompressible
    hemline.write_pcd(str(big), c, "binary")
    args = ["--config", config_xml(tmp_path / "c.xml"), "--primitives",
            primitives_json(tmp_path / "p.json")]
    p = run("filter", *args, big, d / "out.pcd")  # 40 000 points as PCD do not fit in 64 kB
    assert p.returncode == 1 and "No space left on device" in p.stderr, p.stderr
    assert good.read_text() == '{"good": true}\n'
    assert sorted(os.listdir(d)) == ["r.json"]  # no temporary left behind


def test_a_read_only_filesystem_fails(tmp_path, tmpfs):
    d = tmpfs("64k", readonly=True)
    p = run("sim", "cap", "--json", d / "cap.json", timeout=60)
    assert p.returncode == 1 and "cap.json" in p.stderr and "Read-only" in p.stderr, p.stderr


def test_filter_in_place_with_a_bad_output_keeps_the_input(tmp_path):
    src = tmp_path / "in.pcd"
    small_cloud(src)
    before = src.read_bytes()
    p = run("filter", "--config", config_xml(tmp_path / "c.xml"), "--primitives",
            primitives_json(tmp_path / "p.json"), src, src, "--depth-out",
            tmp_path / "missing" / "d.png")
    fails_cleanly(p, "d.png: the directory")
    assert src.read_bytes() == before


def test_device_nodes_and_symlinks_are_never_replaced(tmp_path):
    dev = tmp_path / "null"
    os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))  # a copy of /dev/null
    p = run("sim", "cap", "--json", dev, timeout=60)
    fails_cleanly(p, "is not a regular file")
    assert stat.S_ISCHR(os.lstat(dev).st_mode)
    target = tmp_path / "target.json"
    target.write_text("keep\n")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    p = run("sim", "cap", "--json", link, timeout=60)
    fails_cleanly(p, "is a symbolic link")
    assert link.is_symlink() and target.read_text() == "keep\n"


def test_a_failed_png_write_keeps_the_old_png(tmp_path, tmpfs):
    d = tmpfs("16k")
    old = np.full((4, 4, 3), 7, np.uint8)
    hemline.write_color_png(str(d / "a.png"), old)
    before = (d / "a.png").read_bytes()
    noise = np.random.default_rng(2).integers(0, 255, (200, 200, 3), np.uint8)  # ~120 kB as PNG
    with pytest.raises(ValueError, match="No space left on device"):
        hemline.write_color_png(str(d / "a.png"), noise)
    assert (d / "a.png").read_bytes() == before


# --- 6, 7. resumes refuse what they cannot join ----------------------------------------------


def test_sim_record_resume_refuses_another_seed(tmp_path):
    out = tmp_path / "rec"
    args = [ROOT / "data" / "scenes" / "spread_pants.json", "--script",
            ROOT / "data" / "scenes" / "still.json", "--preview-every", "0", "--out", out]
    p = run("sim", "record", *args, timeout=300)
    assert p.returncode == 0, p.stderr
    p = run("sim", "record", *args, "--resume", "--seed", "5", timeout=300)
    fails_cleanly(p, "the recording was made with another 'seed'")


def test_sim_cap_resume_counts_add_up(tmp_path):
    out = tmp_path / "cap"
    p = run("sim", "cap", "--episodes", "2", "--out", out, timeout=300)
    assert p.returncode == 0, p.stderr
    journal = out / "trials.jsonl"
    lines = sorted(journal.read_text().splitlines(), key=lambda l: json.loads(l)["trial"])
    journal.write_text(lines[0] + "\n" + lines[1][: len(lines[1]) // 2])  # a torn last line
    p = run("sim", "cap", "--episodes", "1", "--out", out, "--resume", timeout=300)
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert sum(s["outcomes"].values()) == 1 and s["run_now"] == 0  # fewer asked: those counted
    (out / "trials.jsonl").write_text(lines[0] + "\n" + "garbage\n")
    p = run("sim", "cap", "--episodes", "2", "--out", out, "--resume")
    fails_cleanly(p, "trials.jsonl: line 2: not JSON")


# --- 8. robot geometry is never dropped silently ---------------------------------------------


def test_urdf_with_a_loop_or_nan_is_an_error(tmp_path):
    text = URDF.read_text()
    loop = tmp_path / "loop.urdf"
    loop.write_text(text.replace('<parent link="base"/><child link="la_base"/>',
                                 '<parent link="la_link5"/><child link="la_base"/>'))
    nan = tmp_path / "nan.urdf"
    nan.write_text(text.replace('<box size="0.16 0.16 0.03"/>', '<box size="nan 0.16 0.03"/>', 1))
    joints = ROOT / "data" / "robot" / "zero_joints.json"
    small_cloud(tmp_path / "in.pcd")
    for urdf, says in ((loop, "not connected to the root"), (nan, "could be read")):
        p = run("filter", "--config", config_xml(tmp_path / "c.xml"), "--urdf", urdf, "--joints",
                joints, tmp_path / "in.pcd", tmp_path / "out.pcd")
        fails_cleanly(p, says)  # urdfdom's own messages are inside that one line


# --- 10. readers -----------------------------------------------------------------------------


def test_ascii_pcd_cut_mid_line(tmp_path):
    p = tmp_path / "a.pcd"
    c = hemline.OrganizedCloud.from_xyz(np.full((3, 3), 12582912.0, np.float32))
    hemline.write_pcd(str(p), c, "ascii")
    text = p.read_text()
    p.write_text(text.rstrip("\n")[:-6])  # "12582912" → "12"
    with pytest.raises(ValueError, match="has no end"):
        hemline.read_pcd(str(p))


def test_camera_json_width_out_of_range(tmp_path):
    cam = tmp_path / "cam.json"
    cam.write_text(json.dumps({"width": 4294967936, "height": 480, "fx": 525, "fy": 525,
                               "cx": 319.5, "cy": 239.5}))
    with pytest.raises(ValueError, match="'width' = 4294967936 is out of range"):
        hemline.read_camera_json(str(cam))
    cam.write_text('{"width": 1e400}')
    with pytest.raises(ValueError, match="cam.json"):
        hemline.read_camera_json(str(cam))


def test_a_small_compressed_pcd_claiming_a_huge_cloud(tmp_path):
    header = ("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 20000\n"
              "HEIGHT 4000\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 80000000\nDATA binary_compressed\n")
    usize = 80000000 * 12
    body = (100000).to_bytes(4, "little") + usize.to_bytes(4, "little") + b"\x00" * 100000
    p = tmp_path / "liar.pcd"
    p.write_bytes(header.encode() + body)
    with pytest.raises(ValueError, match="impossible|decompresses"):
        hemline.read_pcd(str(p))


def test_a_named_pipe_is_refused_not_waited_on(tmp_path):
    fifo = tmp_path / "in.pcd"
    os.mkfifo(fifo)
    p = run("info", fifo, timeout=10)
    fails_cleanly(p, "is not a regular file")


def test_ply_with_data_past_the_declared_count(tmp_path):
    p = tmp_path / "a.ply"
    p.write_text("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                 "property float z\nend_header\n0 0 0\n1 1 1\n")
    with pytest.raises(ValueError, match="past the elements the header declares"):
        hemline.read_ply(str(p))


def test_convert_keeps_the_pcd_viewpoint(tmp_path):
    src = tmp_path / "a.pcd"
    src.write_text("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\n"
                   "HEIGHT 1\nVIEWPOINT 1 2 3 0 1 0 0\nPOINTS 1\nDATA ascii\n0 0 1\n")
    p = run("convert", src, tmp_path / "b.pcd")
    assert p.returncode == 0, p.stderr
    _, header = hemline.read_pcd_file(str(tmp_path / "b.pcd"))
    assert list(header["viewpoint"]) == [1, 2, 3, 0, 1, 0, 0]


def test_python_errors_are_never_empty_and_are_value_errors(tmp_path):
    bad = tmp_path / "caf\udce9.pcd"  # a file name that is not UTF-8
    with pytest.raises(ValueError) as e:
        hemline.read_pcd(os.fsencode(bad).decode("utf-8", "surrogateescape"))
    assert "caf" in str(e.value)
    with pytest.raises(ValueError):
        hemline.SequenceReader(str(tmp_path / ("x" * 10)))


def test_python_values_are_not_cast_silently(tmp_path):
    c = hemline.OrganizedCloud.from_xyz(np.zeros((2, 3), np.float32))
    with pytest.raises(ValueError, match="whole numbers"):
        c.rgb = np.full((2, 3), 300.7)
    with pytest.raises(ValueError, match=r"must lie in \[0, 255\]"):
        c.rgb = np.full((2, 3), 300)
    with pytest.raises(ValueError, match="triangles"):
        hemline.write_obj(str(tmp_path / "m.obj"), np.zeros((3, 3)), np.array([[0, 1, 2**32]]))


def test_policy_pipe_whose_peer_closes_fails(tmp_path):
    p = run("policy", "pipe", input="INIT 2 5 1000 0\nX0 1 1\nSIGMA0 0.5\n")
    fails_cleanly(p, "the peer closed the pipe")
    p = run("policy", "pipe", input="INIT 2 5 1000 0\nX0 1 1\nSIGMA0 0.5\nTELL 1 1\n")
    fails_cleanly(p, "TELL ended after 2 of 6 values")
