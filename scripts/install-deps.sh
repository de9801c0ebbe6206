#!/usr/bin/env bash
# Installs exactly the Debian packages hemline's build and tests need. Idempotent; quiet when all
# packages are present. Runs as root (uses sudo when it is not root and sudo exists).
#   scripts/install-deps.sh           build + tests + Python bindings + fuzzing
#   scripts/install-deps.sh --bench   additionally the peers the benchmarks compare against
#                                     (PCL, pagmo, python3-cmaes, Bullet, Embree)
set -euo pipefail

packages=(
  cmake ninja-build g++ make pkg-config
  clang clang-format libclang-rt-14-dev        # formatting check, libFuzzer + ASan/UBSan
  libeigen3-dev libre2-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  nlohmann-json3-dev liblzf-dev libpng-dev libpugixml-dev liburdfdom-dev libconsole-bridge-dev liborocos-kdl-dev
  libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
  python3-dev pybind11-dev python3-numpy python3-pytest python3-distributed
  doxygen                                      # the API reference (make docs), checked in CI
  valgrind                                     # the Python views' lifetime tests
)
if [[ "${1:-}" == "--bench" ]]; then
  packages+=(libpcl-dev libpagmo-dev python3-cmaes libbullet-dev libembree-dev libopencv-contrib-dev
            libboost-graph-dev python3-skimage python3-networkx)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null; then SUDO=sudo; else
    echo "install-deps: missing packages (${missing[*]}) and not root; run as root" >&2
    exit 1
  fi
fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
