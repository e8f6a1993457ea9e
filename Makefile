# raycode: `make demo` and `make test` do all the set-up they need on a fresh Debian 12 machine.
PRESET   ?= release
BUILD    := build/$(PRESET)
JOBS     ?= $(shell nproc)
PACKAGES := $(shell grep -v '^\#' scripts/debian-packages.txt)
VENV     := .venv
PY       := $(VENV)/bin/python

.PHONY: all deps venv configure build python wheel test test-sanitize test-tsan fuzz-smoke demo bench report clean format

all: build

# Install the Debian packages that are missing (one list: scripts/debian-packages.txt).
deps:
	@missing=""; for p in $(PACKAGES); do dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi

# Python tools (numpy for the file-format checks, pytest) in a local .venv.
$(VENV)/.stamp: scripts/requirements.txt | deps
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r scripts/requirements.txt
	touch $@
venv: $(VENV)/.stamp

$(BUILD)/build.ninja: | deps
	cmake --preset $(PRESET)
configure: $(BUILD)/build.ninja

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The Python module (docs/python.md) into .venv: scikit-build-core with .venv's nanobind (no
# build isolation, so no download) in a kept build folder, so a second run only rebuilds what
# changed; the library is compiled once more there (position-independent; through ccache when
# it is installed).
PY_BUILD := build/python
python: venv
	CMAKE_BUILD_PARALLEL_LEVEL=$(JOBS) $(PY) -m pip install -q --no-build-isolation --no-deps -Cbuild-dir=$(PY_BUILD) .

# The wheel others can install (docs/python.md, "Installing the wheel"), into $(WHEEL_DIR)/: the
# module of `make python`'s build folder (nothing compiled again), repaired by auditwheel into a
# manylinux wheel that bundles oneTBB and assimp (scripts/build_wheel.sh).
WHEEL_DIR := dist
wheel: python
	CMAKE_BUILD_PARALLEL_LEVEL=$(JOBS) PYTHON=$(abspath $(PY)) BUILD_DIR=$(abspath $(PY_BUILD)) scripts/build_wheel.sh $(abspath $(WHEEL_DIR))

# RAYCODE_PYTHON_MODULE=required: the module's tests fail, not skip, when it does not import,
# and the wheel's (tests/python/test_wheel.py) when $(WHEEL_DIR)/ holds no wheel.
test: build python wheel
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)
	RAYCODE_BIN=$(BUILD)/bin/raycode RAYCODE_PYTHON=$(abspath $(PY)) RAYCODE_PYTHON_MODULE=required \
	  RAYCODE_WHEEL_DIR=$(abspath $(WHEEL_DIR)) $(PY) -m pytest -q tests/python

# The CTest suite under ASan + UBSan (the debug preset): any report fails its test. No
# benchmarks (nothing runs them here, and they double the sanitized build).
SAN_BUILD := build/debug
SAN_ENV   := ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:strict_string_checks=1:check_initialization_order=1 \
             UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
test-sanitize: | deps
	cmake --preset debug -DRAYCODE_BENCH=OFF
	cmake --build $(SAN_BUILD) -j $(JOBS)
	$(SAN_ENV) ctest --test-dir $(SAN_BUILD) --output-on-failure -j $(JOBS)

# The multi-threaded tests under ThreadSanitizer (the tsan preset): parallel builds at 1, 2 and
# all threads, and one Accel built in parallel and traced from many threads at once. oneTBB's
# synchronization reaches TSan through the ITT collector of tests/tsan/; any report fails.
TSAN_BUILD ?= build/tsan
TSAN_TARGETS := test_build test_sbvh test_traversal test_stackless_traversal raycode_tbb_itt_to_tsan
TSAN_TESTS := ^(Build[.](EveryBuilderValidOnAdversarialScenes|EpoMatchesBruteForce|SahDeterministicAcrossThreadCounts|SahConfigRespected)|Sbvh[.](SameTreeWhateverTheThreadCount|BigTrianglesAmongSmallOnes)|Traversal[.]OneAccelTracedFromManyThreadsAtOnce|StacklessTraversal[.]StackRandomIsReproduciblePerSeed)$$
TSAN_ENV := INTEL_LIBITTNOTIFY64=$(abspath $(TSAN_BUILD))/lib/libraycode_tbb_itt_to_tsan.so INTEL_ITTNOTIFY_GROUPS=sync \
            TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$(abspath tests/tsan/suppressions.txt)
test-tsan: | deps
	cmake --preset tsan -B $(TSAN_BUILD) $(TSAN_CMAKE_ARGS)
	cmake --build $(TSAN_BUILD) -j $(JOBS) --target $(TSAN_TARGETS)
	$(TSAN_ENV) ctest --test-dir $(TSAN_BUILD) --output-on-failure -j $(JOBS) -R '$(TSAN_TESTS)'

# Every libFuzzer harness of fuzz/ for FUZZ_SECONDS each (clang, ASan + UBSan; the fuzz preset):
# any crash, leak or sanitizer report fails. docs/testing.md says how to fuzz for longer.
FUZZ_BUILD   := build/fuzz
FUZZ_SECONDS ?= 30
FUZZERS      := $(basename $(notdir $(wildcard fuzz/fuzz_*.cpp)))
fuzz-smoke: | deps
	cmake --preset fuzz
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzzers
	@for f in $(FUZZERS); do \
	  echo "== $$f ($(FUZZ_SECONDS) s)"; \
	  FUZZ_BUILD=$(FUZZ_BUILD) scripts/fuzz.sh $$f -max_total_time=$(FUZZ_SECONDS) 2>$(FUZZ_BUILD)/$$f.log \
	    || { tail -n 60 $(FUZZ_BUILD)/$$f.log; echo "fuzz-smoke: $$f failed (log $(FUZZ_BUILD)/$$f.log)"; exit 1; }; \
	  grep -E '^(#[0-9]+.*DONE|stat::number_of_executed_units|stat::peak_rss_mb)' $(FUZZ_BUILD)/$$f.log || true; \
	done

demo: build
	./scripts/demo.sh $(BUILD)/bin/raycode out/demo

# The full study of docs/report.md on the benchmark scenes beside the checkout (the procedural
# scenes when that folder is absent): out/report/index.html and results.json.
SHARED_SCENES ?= ../shared/scenes
REPORT_SCENES := $(wildcard $(SHARED_SCENES)/*.obj.gz $(SHARED_SCENES)/*.ply.gz)
REPORT_OUT    ?= out/report
# The page is drawn by .venv's raycode.report (make python puts the module there).
report: build python
	RAYCODE_PYTHON=$(abspath $(PY)) $(BUILD)/bin/raycode report $(foreach s,$(REPORT_SCENES),--scene $(s)) --out $(REPORT_OUT) $(REPORT_ARGS)

bench: build
	$(BUILD)/bin/raycode bench

format:
	clang-format -i $$(git ls-files '*.hpp' '*.cpp' '*.cu')

clean:
	rm -rf build out
