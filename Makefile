# The two commands of the README, and a few more. Each target installs what it needs first
# (Debian packages through scripts/install-deps.sh, as root).
.PHONY: all deps build demo test bench fuzz format format-check check-tree docs clean

# CI (CI=true in the environment) builds with warnings as errors, in its own build-ci/.
PRESET ?= $(if $(CI),ci,default)
BUILD_DIR := $(if $(filter ci,$(PRESET)),build-ci,build)

all: build

deps:
	@scripts/install-deps.sh

build: deps
	@cmake --preset $(PRESET) >/dev/null
	@cmake --build --preset $(PRESET)

## Main job on a built-in default: a real Kinect scene (or a generated one) → summary + out/*.png,
## then the simulated workcell: a knit cap dropped on the table and picked up by one hand, recorded
## by the virtual Kinect → out/sim-record (sequence + previews); last, pants spread on the table,
## recorded and their openings detected (thesis 4.2) → out/detect-spread (JSON + figures)
demo: build
	./$(BUILD_DIR)/apps/hemline/hemline demo --out out
	rm -rf out/sim-record out/spread-record
	./$(BUILD_DIR)/apps/hemline/hemline sim record --out out/sim-record --fps 5
	./$(BUILD_DIR)/apps/hemline/hemline sim record data/scenes/spread_pants.json \
	  --script data/scenes/still.json --out out/spread-record
	./$(BUILD_DIR)/apps/hemline/hemline detect spread out/spread-record --table z --out out/detect-spread

## Whole test suite: C++ (GoogleTest) and Python (pytest, CLI) through CTest
test: build
	ctest --preset $(PRESET)

## Benchmarks side by side with peers (installs PCL, pagmo, python3-cmaes for the comparison)
bench:
	@scripts/install-deps.sh --bench
	@cmake --preset default >/dev/null
	@cmake --build --preset default
	./build/bench/pcd_read_bench
	./build/bench/filter_bench
	./build/bench/model_bench
	./build/bench/sim_bench
	./build/bench/kinect_bench
	./build/bench/detect_bench
	./build/bench/held_bench
	PYTHONPATH=build/python /usr/bin/python3 bench/held_py_bench.py
	bench/cmaes_bench.sh build out/cmaes-bench
	PYTHONPATH=build/python HEMLINE_CLI=build/apps/hemline/hemline /usr/bin/python3 bench/distributed_bench.py --out out/bench-dist

## libFuzzer + ASan/UBSan on every reader (60 s each)
fuzz: deps
	scripts/fuzz.sh 60

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

format-check:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format --dry-run -Werror

## Tree rules: no include of another module's private header, no "session N" anywhere
check-tree:
	python3 scripts/check_tree.py

## API reference from the public headers → build/docs/html/index.html (fails on any warning)
docs: deps
	@mkdir -p build/docs
	HEMLINE_DOCS_OUT=build/docs doxygen docs/Doxyfile
	@echo "wrote build/docs/html/index.html"

clean:
	rm -rf build build-ci build-debug build-fuzz out
