# The front door. Every target installs what is missing, configures and builds first.
BUILD      ?= build
JOBS       ?= 2
CMAKE_ARGS ?=
ifeq ($(CI),true)
  CMAKE_ARGS += -DVALVED_WERROR=ON
endif

.PHONY: all deps configure build test demo demo-dds soak soak-lockstep bench bench-quick faults format clean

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

format:
	@git ls-files '*.hpp' '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD)
