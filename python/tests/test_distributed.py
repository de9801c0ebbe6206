"""Studies in shards and on Dask: one process, 3 shards merged and a 2-worker LocalCluster give
byte-identical files; a worker killed mid-run loses no trial and doubles none; bad shards are
named errors."""
import os
import pathlib
import signal
import subprocess
import threading
import time

import pytest

CLI = os.environ.get("HEMLINE_CLI") or str(pathlib.Path(__file__).resolve().parents[2] / "build" / "apps" / "hemline" / "hemline")
POLICY = ["policy", "study", "--sessions", "6", "--panels", "a"]  # 5 variants: 30 trials
CAP = ["sim", "cap", "--episodes", "6"]  # ~3 s an episode


def run(*args, check=True):
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"{args}: exit {p.returncode}: {p.stderr}")
    return p


def files(d):
    from hemline.distributed import study_files

    return study_files(d, timings=True)  # every file as bytes


def assert_same(a, b):
    fa, fb = files(a), files(b)
    assert sorted(fa) == sorted(fb)
    differ = [k for k in fa if fa[k] != fb[k]]
    assert not differ, f"{a} and {b} differ in {differ}"


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed", reason="python3-distributed not installed")
    c = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                 dashboard_address=None)
    client = distributed.Client(c)
    yield client
    client.close()
    c.close()


def test_shards_merged_equal_one_run(tmp_path):
    run(*POLICY, "--threads", "2", "--out", tmp_path / "one")
    for k in (1, 2, 3):
        run(*POLICY, "--shard", f"{k}/3", "--threads", "1", "--out", tmp_path / f"s{k}")
    # given in any order
    run("merge", "--out", tmp_path / "merged", tmp_path / "s3", tmp_path / "s1", tmp_path / "s2")
    assert_same(tmp_path / "one", tmp_path / "merged")
    assert len((tmp_path / "merged" / "trials.jsonl").read_text().splitlines()) == 30


def test_merge_refuses_what_is_not_one_study(tmp_path):
    for k in (1, 2, 3):
        run(*POLICY, "--shard", f"{k}/3", "--out", tmp_path / f"s{k}")
    s1, s2, s3 = (tmp_path / f"s{k}" for k in (1, 2, 3))
    out = tmp_path / "m"

    def refused(*dirs, says):
        p = run("merge", "--out", out, *dirs, check=False)
        assert p.returncode != 0 and says in p.stderr, p.stderr
        assert len(p.stderr.strip().splitlines()) == 1

    refused(s1, s2, says="shard 3/3 of the study 'policy figure 6.8' is missing")
    refused(s1, s1, s2, s3, says="shard 1/3 is given twice")
    run("policy", "study", "--sessions", "6", "--panels", "b", "--shard", "2/3", "--out", tmp_path / "b")
    refused(s1, tmp_path / "b", s3, says="the setting 'variants' differs")
    run("policy", "study", "--sessions", "5", "--panels", "a", "--shard", "2/3", "--out", tmp_path / "n")
    refused(s1, tmp_path / "n", s3, says="30 and 25 trials")
    run(*POLICY, "--shard", "2/4", "--out", tmp_path / "four")
    refused(s1, tmp_path / "four", s3, says="another shard count")
    refused(s1, s2, s3, tmp_path / "four", says="another shard count")
    # a shard that lacks trials, or holds another shard's
    lines = (s2 / "trials.jsonl").read_text().splitlines(keepends=True)
    (s2 / "trials.jsonl").write_text("".join(lines[:4]))
    refused(s1, s2, s3, says="lacks 6 of its 10 trials")
    (s2 / "trials.jsonl").write_text("".join(lines) + (s1 / "trials.jsonl").read_text().splitlines(keepends=True)[0])
    refused(s1, s2, s3, says="holds trial 0, which belongs to shard 1/3")
    (s2 / "trials.jsonl").write_text("".join(lines + lines[:1]))
    refused(s1, s2, s3, says="trial 1")
    (s2 / "trials.jsonl").write_text("".join(lines))
    refused(s1, s2, s3, tmp_path / "nothing", says="not a directory")
    p = run("merge", "--out", s1, s1, s2, s3, check=False)
    assert p.returncode != 0 and "merge into another directory" in p.stderr
    for bad in ("0/3", "4/3", "1/0", "x"):
        p = run(*POLICY, "--shard", bad, "--out", tmp_path / "bad", check=False)
        assert p.returncode != 0 and f"shard '{bad}'" in p.stderr, p.stderr


def test_cluster_equals_one_run_and_resumes(tmp_path, cluster):
    from hemline import distributed as hd

    run(*POLICY, "--threads", "1", "--out", tmp_path / "one")
    r = hd.run_study(cluster, POLICY[:2], POLICY[2:], trials=30, out=tmp_path / "dask", batch=4,
                     cli=CLI, progress=False)
    assert r["shards"] == 8 and r["run"] == 8 and r["kept"] == 0
    assert_same(tmp_path / "one", tmp_path / "dask")
    # run again: the shards are kept, nothing runs, the same files
    r = hd.run_study(cluster, POLICY[:2], POLICY[2:], trials=30, out=tmp_path / "dask", batch=4,
                     cli=CLI, progress=False)
    assert r["run"] == 0 and r["kept"] == 8
    assert_same(tmp_path / "one", tmp_path / "dask")
    # another cut into the same directory is refused, not joined
    with pytest.raises(hd.StudyFailed, match="this run makes 3 shards"):
        hd.run_study(cluster, POLICY[:2], POLICY[2:], trials=30, out=tmp_path / "dask", batch=10,
                     cli=CLI, progress=False)
    with pytest.raises(hd.StudyFailed, match="was run as"):
        hd.run_study(cluster, POLICY[:2], [*POLICY[2:], "--reading", "hemline"], trials=30,
                     out=tmp_path / "dask", batch=4, cli=CLI, progress=False)
    with pytest.raises(ValueError, match="--out"):
        hd.run_study(cluster, "policy study", ["--out", "x"], trials=3)
    with pytest.raises(ValueError, match="trials"):
        hd.run_study(cluster, "policy study", [], trials=0)
    # a shard the CLI refuses is named with the CLI's error
    with pytest.raises(hd.StudyFailed, match="shard 1/1 .*sessions = 0 must be >= 1"):
        hd.run_study(cluster, "policy study", ["--sessions", "0"], trials=1,
                     out=tmp_path / "bad", cli=CLI, progress=False)


def test_a_worker_killed_mid_run_loses_and_doubles_no_trial(tmp_path, cluster):
    from hemline import distributed as hd

    run(*CAP, "--threads", "2", "--out", tmp_path / "one")
    killed = []

    def kill_one():
        # once a shard runs, kill the worker process running it (its nanny starts another)
        for _ in range(600):
            busy = [w for w, tasks in cluster.processing().items() if tasks]
            if busy:
                time.sleep(1.0)  # the CLI has started and is simulating
                pid = cluster.run(os.getpid, workers=[busy[0]])[busy[0]]
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
                return
            time.sleep(0.05)

    t = threading.Thread(target=kill_one)
    t.start()
    r = hd.run_study(cluster, CAP[:2], CAP[2:], trials=6, out=tmp_path / "dask", batch=1,
                     cli=CLI, progress=False)
    t.join()
    assert killed, "no worker was killed"
    assert r["shards"] == 6
    assert_same(tmp_path / "one", tmp_path / "dask")
    indices = [line.split(",")[0] for line in (tmp_path / "dask" / "trials.jsonl").read_text().splitlines()]
    assert len(indices) == 6 and len(set(indices)) == 6


def test_the_shell_form_runs_a_study(tmp_path):
    pytest.importorskip("distributed", reason="python3-distributed not installed")
    import sys

    run(*POLICY, "--out", tmp_path / "one")
    env = dict(os.environ, HEMLINE_CLI=CLI)
    p = subprocess.run([sys.executable, "-m", "hemline.distributed", "--local", "1", "--trials", "30",
                        "--batch", "10", "--out", str(tmp_path / "dask"), "--", *POLICY],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr
    assert '"shards": 3' in p.stdout
    assert "distributed: 3/3 shards (30 trials)" in p.stderr
    assert_same(tmp_path / "one", tmp_path / "dask")
    p = subprocess.run([sys.executable, "-m", "hemline.distributed", "--trials", "3", "--out",
                        str(tmp_path / "x"), "--", *POLICY, "--out", "y"],
                       capture_output=True, text=True, env=env)
    assert p.returncode == 1 and "leave it out of args" in p.stderr


def test_spread_study_shards_merge_with_their_figures(tmp_path):
    run("detect", "study", "--threads", "2", "--figures", "1", "--out", tmp_path / "one")
    for k in (1, 2):
        run("detect", "study", "--threads", "1", "--figures", "1", "--shard", f"{k}/2", "--out", tmp_path / f"s{k}")
    run("merge", "--out", tmp_path / "m", tmp_path / "s1", tmp_path / "s2")
    from hemline.distributed import study_files

    one, merged = study_files(tmp_path / "one"), study_files(tmp_path / "m")
    assert any(k.startswith("figures/") for k in one) and len(one["trials.jsonl"]) == 72
    assert one == merged  # the figures and table.md byte for byte, the JSON but the timings
