# The front door. Every target installs what is missing, configures and builds first.
BUILD      ?= build
JOBS       ?= 2
CMAKE_ARGS ?=
ifeq ($(CI),true)
  CMAKE_ARGS += -DVALVED_WERROR=ON
endif

.PHONY: all deps configure build test demo demo-dds bench bench-quick faults format clean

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

faults: build
	@scripts/faults $(BUILD)

bench: build
	@scripts/run-benches $(BUILD) full

bench-quick: build
	@scripts/run-benches $(BUILD) quick

format:
	@git ls-files '*.hpp' '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD)
