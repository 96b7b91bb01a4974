# armxfer: the two commands of the README, and a few helpers. Everything is installed by
# scripts/bootstrap.sh from Debian's packages; nothing is downloaded by CMake.
SHELL := /bin/bash
JOBS ?= 2
STUDY_ARGS ?=

.PHONY: all bootstrap build study study-quick demo test test-release test-sanitize test-gcc fuzz-smoke test-docs fuzz bench docs clean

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

# Builds and runs every test: Release (clang++-14), then every layer under ASan + UBSan, then the
# umbrella header, the core tests and the examples built with g++, then each fuzz target for 20 s,
# then the Doxygen site (which fails on a warning). Each step prints its time.
test: test-release test-sanitize test-gcc fuzz-smoke test-docs

# $(call timed,NAME,COMMANDS): runs COMMANDS (shown), then prints how long they took.
timed = @SECONDS=0; set -x; $(2); rc=$$?; set +x; echo "make $(1): $$SECONDS s"; exit $$rc

test-release: bootstrap
	$(call timed,test-release,cmake --preset release && cmake --build --preset release -j $(JOBS) --target armxfer_tests && ctest --preset release)

test-sanitize: bootstrap
	$(call timed,test-sanitize,cmake --preset sanitize && cmake --build --preset sanitize -j $(JOBS) --target armxfer_tests && ctest --preset sanitize)

test-gcc: bootstrap
	$(call timed,test-gcc,cmake --preset gcc && cmake --build --preset gcc -j $(JOBS) && ctest --preset gcc)

test-docs: bootstrap
	$(call timed,test-docs,cmake --preset release && cmake --build --preset release --target docs)

# Every libFuzzer target (tests/fuzz/) for 20 s on its seed corpus, JOBS at a time, under ASan +
# UBSan: the sanitize preset's fuzz_NAME, which `make test-sanitize` has already built.
fuzz-smoke: bootstrap
	$(call timed,fuzz-smoke,cmake --preset sanitize && cmake --build --preset sanitize -j $(JOBS) --target armxfer_fuzzers && ./scripts/fuzz.sh --seconds 20 --jobs $(JOBS))

# The same for FUZZ_SECONDS (default 600) each, FUZZ_JOBS targets at a time.
FUZZ_SECONDS ?= 600
FUZZ_JOBS ?= 1
fuzz: bootstrap
	cmake --preset sanitize && cmake --build --preset sanitize -j $(JOBS) --target armxfer_fuzzers
	./scripts/fuzz.sh --seconds $(FUZZ_SECONDS) --jobs $(FUZZ_JOBS)

bench: build
	mkdir -p results/bench
	for b in build/release/benchmarks/bench_*; do $$b --benchmark_out=results/bench/$$(basename $$b).json --benchmark_out_format=json; done

docs: bootstrap
	cmake --preset release
	cmake --build --preset release --target docs

clean:
	rm -rf build
