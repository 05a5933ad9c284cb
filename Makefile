# make demo: what the demo needs (gcc, make, libode8; a venv with the package).
# make test: that, plus the ARM toolchain, QEMU and the test extras; then the suite, and
# the slow tests (the package built and installed in a fresh venv).
# Every target that needs the package sets it up, so each works on a fresh clone.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
# the suite on every core (pytest-xdist): its tests are single-threaded walks for the most
# part; then, alone, the ones marked serial (they time replies and wait on timeouts, and a
# loaded core makes them lie)
PYTEST := $(BIN)/python -m pytest -q -n auto --dist worksteal
SERIAL := $(BIN)/python -m pytest -q -m serial
# the suite on the reference: what does not use the extension, less the C and firmware
# files and the console in a browser, whose subject is the same whichever build backs the
# Python API
PURE_SKIP := --ignore tests/test_c_api.py --ignore tests/test_lpc_board.py \
	--ignore tests/test_firmware.py \
	--deselect tests/test_console.py::test_the_console_in_a_headless_browser
PURE := HEXAPOD_PUREPYTHON=1 $(PYTEST) -m 'not slow and not needs_c and not serial' \
	$(PURE_SKIP) && HEXAPOD_PUREPYTHON=1 $(SERIAL) $(PURE_SKIP)
DEMO_PACKAGES := gcc make libode8
TEST_PACKAGES := $(DEMO_PACKAGES) git gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm \
	chromium chromium-driver
SOURCES := pyproject.toml setup.py hexapod/_core.pyx hexapod/_dxl.pxi $(wildcard csrc/*.c csrc/*.h)

.PHONY: help setup setup-test test test-fast test-pure lint format demo bench build firmware \
	mutate clean

help:  ## this list
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  make %-11s %s\n", $$1, $$2}'

setup: $(VENV)/.installed  ## the venv with the package (and gcc, make, libode8)
setup-test: $(VENV)/.installed-test  ## that, the ARM toolchain, QEMU, the test and lint tools

define system_packages
	@missing=$$(for p in $(1); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
		echo "installing system packages: $$missing"; \
		SUDO=$$([ "$$(id -u)" = 0 ] || echo sudo); \
		$$SUDO apt-get update -q && $$SUDO apt-get install -y -q --no-install-recommends $$missing; \
	fi
endef

$(VENV)/.installed: $(SOURCES)
	$(call system_packages,$(DEMO_PACKAGES))
	[ -x $(BIN)/python ] || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e .
	touch $@

$(VENV)/.installed-test: $(VENV)/.installed
	$(call system_packages,$(TEST_PACKAGES))
	$(BIN)/python -m pip install -q -e '.[test,lint]'
	touch $@

test: setup-test  ## the default suite, the pure-Python backend's, then the slow tests
	$(PYTEST) -m 'not slow and not serial'
	$(SERIAL)
	$(PURE)
	$(PYTEST) -m slow

test-fast: setup-test  ## the default suite alone
	$(PYTEST) -m 'not slow and not serial'
	$(SERIAL)

test-pure: setup-test  ## the suite on the pure-Python reference (no extension needed)
	$(PURE)

lint: setup-test  ## ruff check, ruff format --check, mypy (docs/architecture.md)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

format: setup-test  ## ruff format and the safe fixes
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

demo: setup  ## a 20 s simulated tripod walk: report, plots, video in out/walk/; the gait table
	$(BIN)/hexapod walk --gait tripod --seconds 20 --out out/walk --video
	$(BIN)/hexapod gaits --out out/gaits

# after a change in csrc/ or the binding: recompile what changed and relink, in place
# (the editable install then holds the new build: its stamps are renewed)
build:  ## recompile the extension after a change in csrc/ or the binding
	[ -f $(VENV)/.installed-test ] || $(MAKE) setup-test
	$(BIN)/python setup.py -q build_ext --inplace
	touch $(VENV)/.installed $(VENV)/.installed-test

bench: setup-test  ## the benchmarks (bench/), ratios measured side by side
	$(BIN)/python bench/controller.py
	$(BIN)/python bench/sim.py
	$(BIN)/python bench/bus.py
	$(BIN)/python bench/sweep.py
	$(BIN)/python bench/firmware.py
	$(BIN)/python bench/loop.py
	$(BIN)/python bench/console.py

firmware:  ## both boards' images
	$(MAKE) -C firmware BOARD=lpc1752
	$(MAKE) -C firmware BOARD=mps2_an385

clean:  ## build outputs, out/, the firmware's builds
	rm -rf build out *.egg-info hexapod/_core.c hexapod/*.so dist
	$(MAKE) -C firmware clean

# mutation testing (not part of every run; docs/testing.md): score and survivors
mutate: setup-test  ## mutation testing, about 25 minutes (docs/testing.md)
	$(BIN)/python tools/mutate.py
