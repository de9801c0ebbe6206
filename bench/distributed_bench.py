#!/usr/bin/python3
"""One process vs a Dask LocalCluster on the same study, side by side in one run.

    PYTHONPATH=build/python HEMLINE_CLI=build/apps/hemline/hemline \\
        /usr/bin/python3 bench/distributed_bench.py [--trials 50] [--workers 2] [--out out/bench-dist]

1. `task held --garment knit_cap --trials T` in one process with --threads 1 (the baseline) and
   through hemline.distributed.run_study on a LocalCluster of W single-threaded worker processes
   (batch 1: one task per trial); checks that the two directories hold the same files; reports the
   walls and the speed-up.
2. The overhead per task: S tiny tasks (one `policy study --panels a` session of ~10 ms each) through run_study with batch 1, against the same shards run back to back by
   the CLI alone: (distributed wall x W - CLI wall) / S, and the median task wall on a worker.
Writes OUT/bench.json.
"""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import time

from distributed import Client, LocalCluster

from hemline import distributed as hd

CLI = os.environ.get("HEMLINE_CLI", "hemline")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=50)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tiny", type=int, default=40, help="tiny tasks for the overhead")
    ap.add_argument("--out", default="out/bench-dist")
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    held = ["task", "held", "--garment", "knit_cap", "--trials", str(a.trials), "--figures", "0"]

    t0 = time.monotonic()
    subprocess.run([CLI, *held, "--threads", "1", "--out", str(out / "one")], check=True,
                   stdout=subprocess.DEVNULL)
    one_wall = time.monotonic() - t0
    print(f"one process, 1 thread: {one_wall:.1f} s", flush=True)

    cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    client = Client(cluster)
    r = hd.run_study(client, held[:2], held[2:], trials=a.trials, out=out / "dask", batch=1,
                     cli=CLI)
    same = hd.study_files(out / "one") == hd.study_files(out / "dask")  # but the timings
    print(f"LocalCluster, {a.workers} workers: {r['wall_s']:.1f} s, speed-up "
          f"{one_wall / r['wall_s']:.2f}, files identical: {same}", flush=True)

    # overhead: tiny tasks through Dask vs the same shards by the CLI alone
    n = a.tiny
    tiny = ["policy", "study", "--sessions", str(-(-n // 5)), "--panels", "a"]  # 5 variants
    t0 = time.monotonic()
    for k in range(1, n + 1):
        subprocess.run([CLI, *tiny, "--shard", f"{k}/{n}", "--threads", "1", "--out",
                        str(out / "tiny-cli")], check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
    cli_wall = time.monotonic() - t0
    t = hd.run_study(client, tiny[:2], tiny[2:], trials=n, out=out / "tiny-dask", batch=1,
                     cli=CLI, progress=False)
    client.close()
    cluster.close()
    overhead = (t["wall_s"] * a.workers - cli_wall) / n
    res = {
        "held_trials": a.trials,
        "workers": a.workers,
        "one_process_wall_s": one_wall,
        "distributed_wall_s": r["wall_s"],
        "speed_up": one_wall / r["wall_s"],
        "files_identical": same,
        "held_task_wall_median_s": statistics.median(r["task_wall_s"]),
        "tiny_tasks": n,
        "tiny_cli_wall_s": cli_wall,
        "tiny_distributed_wall_s": t["wall_s"],
        "overhead_per_task_s": overhead,
        "tiny_task_wall_median_s": statistics.median(t["task_wall_s"]),
    }
    (out / "bench.json").write_text(json.dumps(res, indent=1) + "\n")
    print(json.dumps(res, indent=1))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
