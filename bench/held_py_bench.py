#!/usr/bin/python3
"""The held-up detector's thinning and cycle search side by side with the Python peers the
issue names, in one run, on the inputs of bench/held_bench.cpp:

  thinning   hemline.zhang_suen_thinning  vs  scikit-image skeletonize (method="zhang")
             on the 640 x 480 image of thick rings, lines and a blob
  cycles     hemline.simple_cycles        vs  networkx simple_cycles on the multigraph
             subdivided (an edge-node per edge) and doubled into arcs — the exact route for
             multigraphs: cycles of length >= 4 come in two orientations, 2-cycles are an
             edge walked back (dropped unless the edge is a loop)
             on the 212-edge ladder (71 rungs + a loop: 2486 cycles)

Usage (after a build): PYTHONPATH=build/python /usr/bin/python3 bench/held_py_bench.py [--reps N]
Needs python3-skimage and python3-networkx (scripts/install-deps.sh --bench). Prints medians and
the ratios peer / hemline (> 1: hemline is faster) and checks that both sides agree.
"""
import argparse
import statistics
import sys
import time

import numpy as np

import hemline


def median_ms(fn, reps):
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times)


def edge_image():
    """bench/held_bench.cpp's edge_image(): rings 3-6 px thick, two lines, a blob."""
    v, u = np.mgrid[0:480, 0:640]
    b = np.zeros((480, 640), np.uint8)
    for k in range(12):
        cx, cy, r, t = 60 + 47 * k, 120 + 25 * (k % 5), 25 + 3 * k, 3 + k % 4
        b[np.abs(np.hypot(u - cx, v - cy) - r) < t / 2] = 1
    for uu in range(20, 620):
        for w in range(5):
            b[300 + w + uu // 40, uu] = 1
            b[420 + w, uu] = 1
    for vv in range(330, 400):
        b[vv, 100 + vv % 7:160] = 1
    return b


def ladder():
    rungs, e = 71, []
    for i in range(rungs):
        e.append((2 * i, 2 * i + 1))
        if i + 1 < rungs:
            e += [(2 * i, 2 * i + 2), (2 * i + 1, 2 * i + 3)]
    e.append((0, 0))
    return 2 * rungs, e


def networkx_cycles(nx, edges):
    d = nx.DiGraph()
    loops = set()
    for k, (a, b) in enumerate(edges):
        node = ("e", k)
        d.add_edge(a, node)
        d.add_edge(node, a)
        if a != b:
            d.add_edge(b, node)
            d.add_edge(node, b)
        else:
            loops.add(node)
    two = longer = 0
    for c in nx.simple_cycles(d):
        if len(c) == 2:
            two += any(x in loops for x in c)
        else:
            longer += 1
    return longer // 2 + two


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reps", type=int, default=7, help="repetitions (medians are reported)")
    args = ap.parse_args()
    try:
        import networkx as nx
        from skimage.morphology import skeletonize
    except ImportError as ex:
        sys.exit(f"held_py_bench: {ex} (scripts/install-deps.sh --bench installs the peers)")
    img = edge_image()
    ours = hemline.zhang_suen_thinning(img)
    theirs = skeletonize(img.astype(bool), method="zhang").astype(np.uint8)
    t_ours = median_ms(lambda: hemline.zhang_suen_thinning(img), args.reps)
    t_sk = median_ms(lambda: skeletonize(img.astype(bool), method="zhang"), args.reps)
    print(f"thinning 640x480: hemline {t_ours:.2f} ms, scikit-image skeletonize(zhang) "
          f"{t_sk:.2f} ms, ratio {t_sk / t_ours:.1f}; skeleton pixels {int(ours.sum())} vs "
          f"{int(theirs.sum())}, {int((ours != theirs).sum())} differ (scikit-image's variant "
          "is not pixel-identical to the 1984 paper's)")
    n, edges = ladder()
    res = hemline.simple_cycles(n, edges)
    ours_n = len(res["cycles"])
    t_ours = median_ms(lambda: hemline.simple_cycles(n, edges), args.reps)
    theirs_n = networkx_cycles(nx, edges)
    t_nx = median_ms(lambda: networkx_cycles(nx, edges), max(1, min(args.reps, 3)))
    print(f"cycles, 212-edge ladder: hemline {t_ours:.2f} ms ({ours_n} cycles, complete "
          f"{res['complete']}), networkx {nx.__version__} simple_cycles on the subdivided "
          f"digraph {t_nx:.0f} ms ({theirs_n} cycles), ratio {t_nx / t_ours:.0f}")
    if ours_n != theirs_n:
        sys.exit("held_py_bench: the cycle counts differ")


if __name__ == "__main__":
    main()
