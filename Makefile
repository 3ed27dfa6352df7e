# The front door. Every target installs what is missing, configures and builds first.
BUILD      ?= build
JOBS       ?= 2
CMAKE_ARGS ?=
ifeq ($(CI),true)
  CMAKE_ARGS += -DVALVED_WERROR=ON
endif

# Sanitizer and fuzz builds (docs/reliability.md): one clang build with ASan+UBSan and libFuzzer's
# coverage serves test-asan and fuzz; TSan has its own and runs the rt, daemon and dds tests.
ASAN_BUILD   ?= build-asan
TSAN_BUILD   ?= build-tsan
FUZZ_SECONDS ?= 60
LAUNCHER     := $(if $(shell command -v ccache),-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
# -O1: a third less compile time than -O2 and still fast enough for the timed tests (their
# ctest timeouts x3); the benchmarks are left out, sanitizers make their numbers meaningless.
SAN_ARGS     := -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" \
                -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" -DVALVED_BENCH=OFF \
                -DVALVED_TEST_TIMEOUT_SCALE=3 $(LAUNCHER) $(CMAKE_ARGS)
SAN_ENV      := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=1 \
                UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
                LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitizers/lsan.supp:print_suppressions=0 \
                TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$(CURDIR)/tests/sanitizers/tsan.supp
# The labels test-tsan runs.
TSAN_LABELS  ?= ^(rt|daemon|dds)$$

.PHONY: all deps configure build test demo demo-dds soak soak-lockstep bench bench-quick faults format clean \
        configure-asan build-asan test-asan configure-tsan build-tsan test-tsan test-asan-ci \
        test-tsan-ci fuzz

all: build

deps:
	@scripts/install-deps

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

test: build
	cd $(BUILD) && ctest -j$(JOBS) --output-on-failure

demo: build
	@scripts/demo $(BUILD)

demo-dds: build
	@scripts/demo-dds $(BUILD)

# The fault matrix in lock-step (FAULT_TRIALS, default 10, per fault); see scripts/faults.
faults: build
	@scripts/faults $(BUILD)

# SOAK_MINUTES (default 30) of the real-time daemon with the schedule looping; see scripts/soak.
soak: build
	@scripts/soak $(BUILD)

# SOAK_VALVES (default 1000) valves of the lock-step soak: heap and descriptors flat.
SOAK_VALVES ?= 1000
soak-lockstep: build
	@$(BUILD)/bin/valve-soak --valves $(SOAK_VALVES) --config etc/valved.yaml --scene etc/scenes/paper.yaml \
	  --out $(BUILD)/soak

bench: build
	@scripts/run-benches $(BUILD) full

bench-quick: build
	@scripts/run-benches $(BUILD) quick

configure-asan: deps
	@CC=clang CXX=clang++ cmake -S . -B $(ASAN_BUILD) $(SAN_ARGS) -DVALVED_SANITIZE=address,undefined \
	  -DVALVED_FUZZ=ON >/dev/null

build-asan: configure-asan
	@cmake --build $(ASAN_BUILD) -j$(JOBS)

# The whole suite under ASan+UBSan (clang), the fuzz targets' replays included.
test-asan: build-asan
	cd $(ASAN_BUILD) && $(SAN_ENV) ctest -j$(JOBS) --output-on-failure

configure-tsan: deps
	@cmake -S . -B $(TSAN_BUILD) $(SAN_ARGS) -DVALVED_SANITIZE=thread >/dev/null

build-tsan: configure-tsan
	@cmake --build $(TSAN_BUILD) -j$(JOBS) --target valved_tests_rt valved_tests_daemon valved_tests_dds

# The tests that run threads of their own (labels rt, daemon, dds) under TSan (gcc).
test-tsan: build-tsan
	cd $(TSAN_BUILD) && $(SAN_ENV) ctest -j$(JOBS) -L '$(TSAN_LABELS)' --output-on-failure

# CI's sanitizer subset, what fits its 45 minutes beside `make test` (docs/reliability.md): the
# fuzz replays and the rt tests under ASan+UBSan, the rt tests under TSan. Each builds only the
# tests it runs.
test-asan-ci: configure-asan
	@cmake --build $(ASAN_BUILD) -j$(JOBS) --target valved_tests_fuzz valved_tests_rt
	cd $(ASAN_BUILD) && $(SAN_ENV) ctest -j$(JOBS) -L '^(fuzz|rt)$$' --output-on-failure

test-tsan-ci: configure-tsan
	@cmake --build $(TSAN_BUILD) -j$(JOBS) --target valved_tests_rt
	cd $(TSAN_BUILD) && $(SAN_ENV) ctest -j$(JOBS) -L '^rt$$' --output-on-failure

# Each libFuzzer target for FUZZ_SECONDS, its corpus seeded from the shipped files.
fuzz: build-asan
	@scripts/run-fuzz $(ASAN_BUILD) $(FUZZ_SECONDS)

format:
	@git ls-files '*.hpp' '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD)
