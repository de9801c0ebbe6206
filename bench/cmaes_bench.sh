#!/usr/bin/env bash
# Active-CMA-ES side by side with its peers, in one run of the shared harness
# (../shared/peers/cmaes/bench.py): hemline (active, passive, k-NN surrogate) against python3-cmaes
# (CyberAgent, Debian) and pagmo's CMA-ES (Debian libpagmo-dev, through bench/pagmo_pipe).
# Sphere, rotated ellipsoid (condition 1e6), Rosenbrock in 2/4/6/10-D, 15 COCO-style runs each
# (x0 ~ U[-4,4]^n, sigma0 = 2, target 1e-8). Writes OUT/results.jsonl, OUT/report.{md,json}.
#   bench/cmaes_bench.sh [BUILD_DIR] [OUT_DIR] [RUNS]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${1:-$here/../build}"
out="${2:-$here/../out/cmaes-bench}"
runs="${3:-15}"
harness="${HEMLINE_PEERS:-$here/../../shared/peers}/cmaes/bench.py"
[[ -f "$harness" ]] || { echo "cmaes_bench: harness not found at $harness" >&2; exit 2; }
hemline="$build/apps/hemline/hemline"
pagmo="$build/bench/pagmo_pipe"
[[ -x "$hemline" ]] || { echo "cmaes_bench: $hemline not built" >&2; exit 2; }
/usr/bin/python3 -c "import cmaes" 2>/dev/null || { echo "cmaes_bench: python3-cmaes missing (scripts/install-deps.sh --bench)" >&2; exit 2; }
solvers="hemline=ext:$hemline policy pipe,hemline-passive=ext:$hemline policy pipe --passive"
solvers+=",hemline-knn=ext:$hemline policy pipe --preselect 60 --k 5,cmaes"
[[ -x "$pagmo" ]] && solvers+=",pagmo=ext:$pagmo"
mkdir -p "$out"
/usr/bin/python3 "$harness" --solvers "$solvers" --funcs sphere,ellipsoid-rot,rosenbrock \
  --dims 2,4,6,10 --runs "$runs" --jobs 2 --out "$out/results.jsonl" > "$out/harness.md"
/usr/bin/python3 "$here/cmaes_report.py" "$out/results.jsonl" "$out"
