# raycode: `make demo` and `make test` do all the set-up they need on a fresh Debian 12 machine.
PRESET   ?= release
BUILD    := build/$(PRESET)
JOBS     ?= $(shell nproc)
PACKAGES := $(shell grep -v '^\#' scripts/debian-packages.txt)
VENV     := .venv
PY       := $(VENV)/bin/python

.PHONY: all deps venv configure build test test-sanitize demo bench clean format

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

test: build venv
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)
	RAYCODE_BIN=$(BUILD)/bin/raycode $(PY) -m pytest -q tests/python

# The CTest suite under ASan + UBSan (the debug preset): any report fails its test. No
# benchmarks (nothing runs them here, and they double the sanitized build).
SAN_BUILD := build/debug
SAN_ENV   := ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:strict_string_checks=1:check_initialization_order=1 \
             UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
test-sanitize: | deps
	cmake --preset debug -DRAYCODE_BENCH=OFF
	cmake --build $(SAN_BUILD) -j $(JOBS)
	$(SAN_ENV) ctest --test-dir $(SAN_BUILD) --output-on-failure -j $(JOBS)

demo: build
	./scripts/demo.sh $(BUILD)/bin/raycode out/demo

bench: build
	$(BUILD)/bin/raycode bench

format:
	clang-format -i $$(git ls-files '*.hpp' '*.cpp' '*.cu')

clean:
	rm -rf build out
