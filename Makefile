# The README's quick start: `make demo` and `make test` set everything up on a fresh Debian 12.
BUILD ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

.PHONY: all deps configure build test demo bench sanitize slow clean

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

demo: build
	$(BUILD)/apps/flyloc/flyloc demo

bench: build
	$(BUILD)/benchmarks/flyloc_bench --benchmark_min_time=0.2

# Address + undefined-behaviour sanitizers, in their own build folder.
sanitize: deps
	cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFLYLOC_SANITIZE=address,undefined -DFLYLOC_BUILD_BENCHMARKS=OFF
	cmake --build build-asan -j $(JOBS)
	LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:fast_unwind_on_malloc=0 \
	  ctest --test-dir build-asan -LE slow --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD) build-asan
