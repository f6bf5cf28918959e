# vkprt: a thin wrapper over CMake. On a fresh Debian 12 machine each target does all set-up:
# installs missing packages (tools/install-deps.sh), configures, builds, then runs.
#   make run    the viewer on the default scene; with no display, the headless demo (images, a scripted
#               cube move and its frame-time report and plots in out/)
#   make test   the whole test suite through ctest (GPU tests run on lavapipe with validation on)
#   make bench  the benchmarks in tools/
#   make test-asan  the whole suite built with AddressSanitizer and UndefinedBehaviorSanitizer (in build-asan)
BUILD ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)

# lavapipe and the loader want a private runtime folder. (Tests fail, not skip, without a device unless
# PRT_ALLOW_SKIP=1: tests/skip_rule.h.)
export XDG_RUNTIME_DIR ?= $(CURDIR)/$(BUILD)/xdg-runtime

.PHONY: all deps configure build run test test-asan bench clean

all: build

deps:
	@tools/install-deps.sh

$(BUILD)/build.ninja: CMakeLists.txt tests/CMakeLists.txt | deps
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) >/dev/null

configure: deps $(BUILD)/build.ninja

build: configure
	@cmake --build $(BUILD) -j $(JOBS)
	@mkdir -p -m 700 $(XDG_RUNTIME_DIR)

run: build
	@if [ -n "$$DISPLAY$$WAYLAND_DISPLAY" ]; then \
	  $(BUILD)/vkprt view scenes/sphere_cube.gltf; \
	else \
	  echo "make run: no display (DISPLAY and WAYLAND_DISPLAY are unset): running the headless demo instead"; \
	  $(BUILD)/vkprt demo --out-dir out && python3 tools/plot-bench out/move_cube.report.json; \
	fi

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The suite under ASan + UBSan: any finding fails the test it happens in (halt_on_error). lavapipe, the loader
# and the validation layer are not instrumented; tools/sanitizers/lsan.supp says which of their allocations
# at exit are not ours to free, and why.
ASAN_BUILD ?= build-asan
test-asan: deps
	@cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPRT_SANITIZE=ON >/dev/null
	@cmake --build $(ASAN_BUILD) -j $(JOBS)
	@mkdir -p -m 700 $(ASAN_BUILD)/xdg-runtime
	@cd $(ASAN_BUILD) && XDG_RUNTIME_DIR=$(CURDIR)/$(ASAN_BUILD)/xdg-runtime \
	  ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=0:$(ASAN_EXTRA) \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tools/sanitizers/lsan.supp:print_suppressions=0 \
	  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS)

# Speed figures (medians), printed with the device they ran on; never part of `make test`.
bench: build
	@$(BUILD)/tools/bench_sh
	@$(BUILD)/tools/bench_bvh
	@python3 tools/bench_bake.py
	@python3 tools/bench_update.py
	@python3 tools/bench_frame.py

clean:
	@rm -rf $(BUILD) $(ASAN_BUILD) out
