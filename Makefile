# armxfer: the two commands of the README, and a few helpers. Everything is installed by
# scripts/bootstrap.sh from Debian's packages; nothing is downloaded by CMake.
JOBS ?= 2
STUDY_ARGS ?=

.PHONY: all bootstrap build study study-quick demo test test-release test-sanitize bench docs clean

all: build

bootstrap:
	./scripts/bootstrap.sh --with-browser

build: bootstrap
	cmake --preset release
	cmake --build --preset release -j $(JOBS)

# The main job: the transfer study (2-DoF -> 3-DoF, 5 seeds), report in results/default/.
study: bootstrap
	cmake --preset release
	cmake --build --preset release -j $(JOBS) --target armxfer_cli
	./build/release/apps/armxfer study $(STUDY_ARGS)

# The same pipeline with small budgets (about 2 minutes), report in results/quick/.
study-quick: bootstrap
	cmake --preset release
	cmake --build --preset release -j $(JOBS) --target armxfer_cli
	./build/release/apps/armxfer study --quick $(STUDY_ARGS)

# The scripted-controller demo (no learning).
demo: build
	./build/release/examples/demo --out results/demo

# Builds and runs every test: Release first, then under ASan + UBSan.
test: test-release test-sanitize

test-release: bootstrap
	cmake --preset release
	cmake --build --preset release -j $(JOBS) --target armxfer_tests
	ctest --preset release

test-sanitize: bootstrap
	cmake --preset sanitize
	cmake --build --preset sanitize -j $(JOBS) --target armxfer_tests
	ctest --preset sanitize

bench: build
	mkdir -p results/bench
	for b in build/release/benchmarks/bench_*; do $$b --benchmark_out=results/bench/$$(basename $$b).json --benchmark_out_format=json; done

docs: bootstrap
	cmake --preset release
	cmake --build --preset release --target docs

clean:
	rm -rf build
