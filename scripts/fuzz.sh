#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and fuzzes every reader for SECONDS each
# (default 60), two at a time: PCD, PLY, the filter's XML configuration, the camera / scene /
# script JSON, the sequence index. Fails on any crash, sanitizer report, leak or hang.
#   scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-60}"
targets=(pcd ply filter_config json sequence)
seeds=(pcd ply filter json sequence)
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz --target "${targets[@]/%/_fuzz}" >/dev/null
work="build-fuzz/corpus"
rm -rf "$work" && mkdir -p "$work"
status=0
run() {  # target seed-dir
  mkdir -p "$work/$1" && cp "fuzz/seeds/$2/"* "$work/$1/"
  # -timeout: an input that takes over 10 s is a failure (a hang), not a reason to stall CI.
  ./build-fuzz/fuzz/${1}_fuzz -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
    -max_len=16384 -print_final_stats=1 -artifact_prefix="build-fuzz/${1}-" "$work/$1" \
    >"build-fuzz/${1}_fuzz.log" 2>&1
}
report() {  # target exit-status
  if [[ $2 == 0 ]]; then
    echo "fuzz: ${1}: $(grep -m1 'stat::number_of_executed_units' "build-fuzz/${1}_fuzz.log" | awk '{print $2}') runs in ${secs}s, no crash"
  else
    echo "fuzz: ${1} FAILED; see build-fuzz/${1}_fuzz.log:" >&2
    tail -40 "build-fuzz/${1}_fuzz.log" >&2
    status=1
  fi
}
for ((i = 0; i < ${#targets[@]}; i += 2)); do
  run "${targets[$i]}" "${seeds[$i]}" & a=$!
  b=""
  if ((i + 1 < ${#targets[@]})); then run "${targets[$i+1]}" "${seeds[$i+1]}" & b=$!; fi
  if wait $a; then report "${targets[$i]}" 0; else report "${targets[$i]}" 1; fi
  if [[ -n $b ]]; then
    if wait $b; then report "${targets[$i+1]}" 0; else report "${targets[$i+1]}" 1; fi
  fi
done
exit $status
