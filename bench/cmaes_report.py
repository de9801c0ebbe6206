#!/usr/bin/env python3
"""Ratios of the CMA-ES benchmark (bench/cmaes_bench.sh): hemline against the better peer."""
import json
import sys
from collections import defaultdict
import statistics as st

rows = [json.loads(l) for l in open(sys.argv[1])]
out = sys.argv[2]
cells = defaultdict(lambda: defaultdict(list))
for r in rows:
    cells[(r["func"], r["dim"])][r["solver"]].append(r)


def summary(rs):
    succ = [r["evals"] for r in rs if r["success"]]
    us = [1e6 * r["solver_cpu_s"] / r["gens"] for r in rs if r["gens"] > 0]
    return {"succ": len(succ), "runs": len(rs),
            "median": st.median(succ) if succ else None,
            "us_per_gen": st.median(us) if us else None}


report = []
lines = ["| func | n | hemline (succ, median) | better peer | ratio to peer | passive/active |"
         " k-NN (succ, median) | plain/k-NN | us/gen hemline, cmaes, pagmo |",
         "|---|---|---|---|---|---|---|---|---|"]
for (f, n) in sorted(cells, key=lambda k: (k[0], k[1])):
    s = {k: summary(v) for k, v in cells[(f, n)].items()}
    h = s.get("hemline")
    peers = [(k, s[k]) for k in ("cmaes", "pagmo") if k in s and s[k]["median"] is not None]
    best = min(peers, key=lambda kv: kv[1]["median"]) if peers else None
    ratio = h["median"] / best[1]["median"] if best and h["median"] else None
    pas = s.get("hemline-passive")
    pa = pas["median"] / h["median"] if pas and pas["median"] and h["median"] else None
    knn = s.get("hemline-knn")
    kr = h["median"] / knn["median"] if knn and knn["median"] and h["median"] else None
    cell = {"func": f, "dim": n, "solvers": s,
            "better_peer": best[0] if best else None, "ratio_to_better_peer": ratio,
            "passive_over_active": pa, "plain_over_knn": kr}
    report.append(cell)
    fmt = lambda x: "-" if x is None else ("%.0f" % x if x >= 10 else "%.2f" % x)
    us = lambda k: fmt(s[k]["us_per_gen"]) if k in s else "-"
    lines.append("| %s | %d | %d/%d, %s | %s %s (%d/%d) | %s | %s | %s | %s | %s, %s, %s |" % (
        f, n, h["succ"], h["runs"], fmt(h["median"]),
        best[0] if best else "-", fmt(best[1]["median"]) if best else "-",
        best[1]["succ"] if best else 0, best[1]["runs"] if best else 0,
        fmt(ratio), fmt(pa), "%d/%d, %s" % (knn["succ"], knn["runs"], fmt(knn["median"])) if knn else "-",
        fmt(kr), us("hemline"), us("cmaes"), us("pagmo")))
open(out + "/report.md", "w").write("\n".join(lines) + "\n")
json.dump(report, open(out + "/report.json", "w"), indent=2)
print("\n".join(lines))
