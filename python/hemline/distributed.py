"""Run a hemline study on a Dask cluster (``distributed``), with the files of one run.

A study verb of the CLI (``task held``, ``detect study``, ``policy study``, ``sim cap
--episodes``) runs its trials by index, and trial *k*'s result depends only on the study's
settings and seed *k* — never on the shard, the worker, the order or the thread count. So a
study splits into shards ``--shard K/N`` (trials K-1, K-1+N, …), each shard runs anywhere, and
``hemline merge`` joins them into the files one process would have written, byte for byte.

:func:`run_study` is that split on Dask: each shard is a task that runs the CLI on a worker
(``--shard K/N --threads 1`` into a temporary directory) and returns the shard's files; the
client writes each finished shard to ``OUT/shards/K-of-N`` (atomically: a shard is there whole or
not at all), shows progress with an ETA, and finally runs ``hemline merge --out OUT``. A task
whose worker died is run again by Dask on another worker (the shard starts afresh; a trial is
never counted twice, as ``merge`` refuses a shard with a trial twice or one lacking). Running
:func:`run_study` again with the same OUT keeps the shards already written and runs only the
others.

Any Dask cluster will do: ``distributed.LocalCluster`` on one machine, ``dask-scheduler`` /
``dask-worker`` started by a Slurm job script or over SSH (docs/distributed.md). The workers
need the ``hemline`` CLI (``cli=`` or ``HEMLINE_CLI`` or ``PATH``) and the shared data if the
study reads it; they need not share a filesystem with the client.

From the shell::

    python3 -m hemline.distributed --local 2 --trials 50 --out out/held-dask -- \\
        task held --garment knit_cap --trials 50
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

__all__ = ["run_study", "StudyFailed", "shard_plan", "study_files"]

# Options the driver sets itself; given in `args` they would make the shards disagree.
_OWN = ("--out", "--shard", "--threads", "--resume")


class StudyFailed(RuntimeError):
    """A shard or the merge failed; the message names which and carries the CLI's error."""


def _cli_path(cli):
    c = cli or os.environ.get("HEMLINE_CLI") or shutil.which("hemline")
    if not c:
        raise StudyFailed("hemline CLI not found: pass cli=, set HEMLINE_CLI or put hemline on PATH")
    return str(c)


def _with_parent(cmd):
    # The CLI dies with the worker that started it (util-linux's setpriv, Linux), so that a
    # killed worker leaves no orphan computing a shard nobody will collect. (Not preexec_fn:
    # it is unsafe in a worker's threads.)
    setpriv = shutil.which("setpriv")
    return [setpriv, "--pdeathsig", "KILL", *cmd] if setpriv else cmd


def shard_plan(trials: int, batch: int = 1) -> int:
    """The number of shards N for `trials` trials in batches of about `batch` each."""
    if not isinstance(trials, int) or isinstance(trials, bool) or trials < 1:
        raise ValueError(f"trials = {trials!r} must be an integer >= 1")
    if not isinstance(batch, int) or isinstance(batch, bool) or batch < 1:
        raise ValueError(f"batch = {batch!r} must be an integer >= 1")
    return math.ceil(trials / batch)


def _shard_task(cli: str, argv: list, k: int, n: int, env: dict) -> dict:
    """Runs shard k/n on a worker; returns its files {relative path: bytes} and the CLI's exit."""
    with tempfile.TemporaryDirectory(prefix=f"hemline-shard-{k}-of-{n}-") as tmp:
        cmd = [cli, *argv, "--shard", f"{k}/{n}", "--threads", "1", "--out", tmp]
        full_env = dict(os.environ)
        full_env.update(env)
        t0 = time.monotonic()
        p = subprocess.run(_with_parent(cmd), capture_output=True, env=full_env)
        if p.returncode < 0:  # killed (by the OOM killer, say): raise, so that Dask retries it
            raise StudyFailed(f"shard {k}/{n}: the CLI was killed by signal {-p.returncode}")
        files = {}
        root = pathlib.Path(tmp)
        for f in sorted(root.rglob("*")):
            if f.is_file():
                files[f.relative_to(root).as_posix()] = f.read_bytes()
        return {
            "k": k,
            "n": n,
            "returncode": p.returncode,
            "stderr": p.stderr.decode(errors="replace")[-4000:],
            "files": files,
            "wall_s": time.monotonic() - t0,
            "host": os.uname().nodename,
        }


def _records(files: dict) -> dict:
    """{directory: (record, journal lines)} of the study records among a shard's files."""
    out = {}
    for rel, data in files.items():
        p = pathlib.PurePosixPath(rel)
        if p.name != "settings.json":
            continue
        d = p.parent.as_posix()
        journal = files.get((p.parent / "trials.jsonl").as_posix(), b"")
        out[d] = (json.loads(data), [l for l in journal.decode().splitlines() if l.strip()])
    return out


def _check_shard(r: dict) -> int:
    """The shard's trial count if it holds every trial of its share, else StudyFailed."""
    k, n = r["k"], r["n"]
    recs = _records(r["files"])
    if not recs:
        raise StudyFailed(f"shard {k}/{n} wrote no study record (exit {r['returncode']}): "
                          f"{r['stderr'].strip()}")
    count = 0
    for d, (rec, lines) in recs.items():
        expected = len(range(k - 1, rec.get("trials", 0), n))
        if rec.get("shard") != f"{k}/{n}" or len(lines) != expected:
            raise StudyFailed(f"shard {k}/{n} ({d or '.'}) holds {len(lines)} of its {expected} "
                              f"trials (exit {r['returncode']}): {r['stderr'].strip()}")
        count += expected
    return count


def _write_shard(shards: pathlib.Path, r: dict, argv: list) -> pathlib.Path:
    """OUT/shards/K-of-N, written whole (a temporary directory renamed into place)."""
    final = shards / f"{r['k']}-of-{r['n']}"
    tmp = pathlib.Path(tempfile.mkdtemp(prefix=f".{final.name}.", dir=shards))
    try:
        for rel, data in r["files"].items():
            f = tmp / rel
            f.parent.mkdir(parents=True, exist_ok=True)
            with open(f, "wb") as fh:
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
        with open(tmp / "shard.json", "w") as fh:
            json.dump({"argv": argv, "shard": f"{r['k']}/{r['n']}"}, fh)
        os.rename(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return final


def _kept_shards(shards: pathlib.Path, argv: list, n: int) -> set:
    """The shards a previous run wrote; refuses those of another command or shard count."""
    kept = set()
    for d in sorted(shards.iterdir()):
        if d.name.startswith("."):
            shutil.rmtree(d, ignore_errors=True)  # an interrupted write: never a shard
            continue
        if not d.is_dir():
            continue
        meta = d / "shard.json"
        if not meta.exists():
            raise StudyFailed(f"{d}: not a shard written by hemline.distributed (no shard.json)")
        m = json.loads(meta.read_text())
        k_s, _, n_s = m.get("shard", "").partition("/")
        if m.get("argv") != argv:
            raise StudyFailed(f"{d} was run as `{' '.join(m.get('argv', []))}`, this run is "
                              f"`{' '.join(argv)}`: use another out directory")
        if n_s != str(n):
            raise StudyFailed(f"{d} is a shard of {n_s}, this run makes {n} shards (another "
                              "trials or batch): use the same, or another out directory")
        kept.add(int(k_s))
    return kept


def _untimed(v):
    if isinstance(v, dict):
        return {k: _untimed(x) for k, x in v.items() if "_ms" not in k}
    if isinstance(v, list):
        return [_untimed(x) for x in v]
    return v


def study_files(directory, timings=False) -> dict:
    """A study directory's files as {relative path: contents}, to compare two runs of a study
    (``study_files(a) == study_files(b)``); OUT/shards is left out. Unless `timings`, JSON and
    JSON-lines files are parsed and their timings (keys containing "_ms": the detectors' run
    times, the only values that differ between two runs of a study) removed; other files are
    bytes."""
    d = pathlib.Path(directory)
    out = {}
    for f in sorted(d.rglob("*")):
        rel = f.relative_to(d)
        if not f.is_file() or rel.parts[0] == "shards":
            continue
        data = f.read_bytes()
        if not timings and f.suffix == ".json":
            data = _untimed(json.loads(data))
        elif not timings and f.suffix == ".jsonl":
            data = [_untimed(json.loads(line)) for line in data.splitlines()]
        out[rel.as_posix()] = data
    return out


def _study_argv(verb, args):
    argv = verb.split() if isinstance(verb, str) else [str(v) for v in verb]
    argv += [str(a) for a in args]
    for a in argv:
        if a.split("=")[0] in _OWN:
            raise ValueError(f"{a}: run_study sets {', '.join(_OWN)} itself; leave it out of args")
    return argv


def _duration(s: float) -> str:
    s = int(round(s))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {(s % 3600) // 60:02d} min"


def run_study(client, verb, args=(), trials=None, out="out/distributed", batch=1, retries=3,
              progress=True, cli=None, env=None):
    """Runs the study `verb args` (e.g. ``"task held"``, ``["--garment", "knit_cap", "--trials",
    "50"]``) on the Dask `client`'s cluster and writes it to `out` as ``hemline VERB ARGS --out
    OUT`` would (merged by ``hemline merge``), the shards kept in OUT/shards.

    trials: the study's trial count (``task held``: --trials per garment; ``policy study``:
        sessions × distinct variants; ``sim cap``: --episodes), which sizes the shards:
        ceil(trials / batch) of them. It only decides how the work is cut — any value gives the
        same files.
    retries: times Dask runs a shard again after it raised (a worker that died is handled by
        the scheduler: its tasks run elsewhere).
    cli: the hemline executable on the workers (default HEMLINE_CLI or PATH there) — the
        merge runs the client's (HEMLINE_CLI or PATH here).
    env: extra environment for the workers' CLI (e.g. HEMLINE_SHARED_DATA).

    Returns {"out", "shards", "run", "kept", "wall_s", "task_wall_s": [...], "merge": stdout}.
    Raises StudyFailed naming the shard (and the CLI's error) when a shard cannot be run, or the
    merge's error (e.g. trials that failed with an error: their records are in OUT).
    """
    from distributed import as_completed  # imported here: the rest of hemline needs no Dask

    argv = _study_argv(verb, args)
    if trials is None:
        raise ValueError("trials: give the study's trial count (it sizes the shards)")
    n = shard_plan(trials, batch)
    out = pathlib.Path(out)
    shards = out / "shards"
    shards.mkdir(parents=True, exist_ok=True)
    kept = _kept_shards(shards, argv, n)
    todo = [k for k in range(1, n + 1) if k not in kept]
    worker_cli = cli or os.environ.get("HEMLINE_CLI") or "hemline"
    t0 = time.monotonic()
    futures = [
        client.submit(_shard_task, worker_cli, argv, k, n, dict(env or {}), retries=retries,
                      pure=False)
        for k in todo
    ]
    walls = []
    done_trials = 0
    try:
        for i, fut in enumerate(as_completed(futures), 1):
            r = fut.result()
            got = _check_shard(r)
            _write_shard(shards, r, argv)
            walls.append(r["wall_s"])
            done_trials += got
            if progress:
                elapsed = time.monotonic() - t0
                left = elapsed / i * (len(todo) - i)
                eta = f", ~{_duration(left)} left   " if i < len(todo) else ""
                print(f"\rdistributed: {i}/{len(todo)} shards ({done_trials} trials), "
                      f"{_duration(elapsed)}{eta}", end="", file=sys.stderr, flush=True)
    except BaseException:
        for f in futures:
            f.cancel()
        raise
    if progress and todo:
        print(file=sys.stderr)
    dirs = [str(shards / f"{k}-of-{n}") for k in range(1, n + 1)]
    m = subprocess.run([_cli_path(cli), "merge", "--out", str(out), *dirs], capture_output=True,
                       text=True)
    if m.returncode != 0:
        raise StudyFailed(f"hemline merge --out {out}: {m.stderr.strip()}")
    return {
        "out": str(out),
        "shards": n,
        "run": len(todo),
        "kept": len(kept),
        "wall_s": time.monotonic() - t0,
        "task_wall_s": walls,
        "merge": m.stdout,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="python3 -m hemline.distributed",
        description="Run a hemline study verb on a Dask cluster: python3 -m hemline.distributed "
        "[--scheduler ADDR | --local N] --trials T --out OUT -- VERB ARGS...")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--scheduler", help="address of a running dask-scheduler (tcp://host:8786)")
    g.add_argument("--local", type=int, default=2, help="else a LocalCluster of N workers (2)")
    ap.add_argument("--trials", type=int, required=True, help="the study's trial count")
    ap.add_argument("--batch", type=int, default=1, help="trials per task (1)")
    ap.add_argument("--retries", type=int, default=3)
    ap.add_argument("--out", required=True)
    ap.add_argument("study", nargs=argparse.REMAINDER, help="-- VERB ARGS (without --out)")
    a = ap.parse_args(argv)
    study = a.study[1:] if a.study[:1] == ["--"] else a.study
    if not study:
        ap.error("give the study after --, e.g. -- task held --garment knit_cap --trials 50")
    from distributed import Client, LocalCluster

    try:
        _study_argv(study, ())
        shard_plan(a.trials, a.batch)
        if a.scheduler:
            client = Client(a.scheduler)
        else:
            cluster = LocalCluster(n_workers=a.local, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        with client:
            r = run_study(client, study, trials=a.trials, out=a.out, batch=a.batch,
                          retries=a.retries)
    except (StudyFailed, ValueError) as e:
        print(f"hemline.distributed: {e}", file=sys.stderr)
        return 1
    sys.stdout.write(r["merge"])
    print(json.dumps({k: v for k, v in r.items() if k != "merge"}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
