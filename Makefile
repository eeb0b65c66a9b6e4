# The README's quick start: `make demo` and `make test` set everything up on a fresh Debian 12.
BUILD ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

.PHONY: all deps configure build test demo bench sanitize slow clean install package

all: build

deps:
	@scripts/install-deps.sh --check 2>/dev/null || scripts/install-deps.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) $(CMAKE_FLAGS)

configure: deps $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# Everything but the long statistical runs (label `slow`, see `make slow`).
test: build
	ctest --test-dir $(BUILD) -LE slow --output-on-failure -j $(JOBS)

slow: build
	ctest --test-dir $(BUILD) -L slow --output-on-failure

# Into PREFIX (default /usr/local; docs/packaging.md says what goes where).
PREFIX ?= /usr/local
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

# The Debian package $(BUILD)/flyloc_<version>_amd64.deb (CPack; docs/packaging.md).
package: build
	cmake --build $(BUILD) --target package

demo: build
	$(BUILD)/apps/flyloc/flyloc demo

bench: build
	$(BUILD)/benchmarks/flyloc_bench --benchmark_min_time=0.2

# Peak memory of localize --video on a 10-minute 720p video (benchmarks/video_memory.sh; DETECTOR=hog
# to detect instead of reading the true boxes; MINUTES=1 for a quick look).
MINUTES ?= 10
.PHONY: bench-memory
bench-memory: build
	benchmarks/video_memory.sh $(BUILD) $(MINUTES)

# libFuzzer targets, one per parser (fuzz/README.md): clang, ASan + UBSan, in build-fuzz; each runs
# FUZZ_SECONDS on a scratch copy of its seed corpus and any crash, leak or timeout fails.
FUZZ_SECONDS ?= 60
.PHONY: fuzz
fuzz: deps
	CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" -DFLYLOC_FUZZ=ON \
	  -DFLYLOC_BUILD_TESTS=OFF -DFLYLOC_BUILD_BENCHMARKS=OFF
	cmake --build build-fuzz --target fuzz_all -j $(JOBS)
	fuzz/run.sh build-fuzz $(FUZZ_SECONDS)

# Address + undefined-behaviour sanitizers, in their own build folder. Any finding fails the run:
# CMake adds -fno-sanitize-recover=all, and the options below stop at the first report. -O1 -g1
# (line tables for the reports' stacks) compiles ~40 % faster than -O2 -g under the sanitizers.
SANITIZE_CONFIGURE = cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DFLYLOC_SANITIZE=address,undefined -DFLYLOC_BUILD_BENCHMARKS=OFF
SANITIZE_ENV = ASAN_OPTIONS=halt_on_error=1:detect_leaks=1 \
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:fast_unwind_on_malloc=0
# CI's subset (make sanitize-ci): the parsers', estimators', pipeline's, vehicles' (simulated and
# MAVLink) and flight-log readers' test executables, with core, geometry, sim and mavlink beneath
# them; ctest selects them by the label each test has for its executable.
SANITIZE_CI_TESTS ?= core_test geometry_test estimation_test pipeline_test io_test mavlink_test vehicle_test flightlog_test
sanitize_empty :=
sanitize_space := $(sanitize_empty) $(sanitize_empty)
SANITIZE_CI_LABELS = ^($(subst $(sanitize_space),|,$(strip $(SANITIZE_CI_TESTS))))$$

# The whole suite (all but `slow`).
sanitize: deps
	$(SANITIZE_CONFIGURE)
	cmake --build build-asan -j $(JOBS)
	$(SANITIZE_ENV) ctest --test-dir build-asan -LE slow --output-on-failure -j $(JOBS)

.PHONY: sanitize-ci
sanitize-ci: deps
	$(SANITIZE_CONFIGURE)
	cmake --build build-asan -j $(JOBS) --target $(SANITIZE_CI_TESTS)
	$(SANITIZE_ENV) ctest --test-dir build-asan -L '$(SANITIZE_CI_LABELS)' --no-tests=error \
	  --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD) build-asan build-fuzz
