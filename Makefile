# make demo: what the demo needs (gcc, make, libode8; a venv with the package).
# make test: that, plus the ARM toolchain, QEMU and the test extras; then the suite, and
# the slow tests (the package built and installed in a fresh venv).
# Every target that needs the package sets it up, so each works on a fresh clone.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
DEMO_PACKAGES := gcc make libode8
TEST_PACKAGES := $(DEMO_PACKAGES) git gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
SOURCES := pyproject.toml setup.py hexapod/_core.pyx hexapod/_dxl.pxi $(wildcard csrc/*.c csrc/*.h)

.PHONY: setup setup-test test demo bench build firmware mutate clean

setup: $(VENV)/.installed
setup-test: $(VENV)/.installed-test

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
	$(BIN)/python -m pip install -q -e '.[test]'
	touch $@

test: setup-test
	$(BIN)/python -m pytest -q
	$(BIN)/python -m pytest -q -m slow

demo: setup
	$(BIN)/hexapod walk --gait tripod --seconds 20 --out out/walk --video
	$(BIN)/hexapod gaits --out out/gaits

# after a change in csrc/ or the binding: recompile what changed and relink, in place
# (the editable install then holds the new build: its stamps are renewed)
build:
	[ -f $(VENV)/.installed-test ] || $(MAKE) setup-test
	$(BIN)/python setup.py -q build_ext --inplace
	touch $(VENV)/.installed $(VENV)/.installed-test

bench: setup-test
	$(BIN)/python bench/controller.py
	$(BIN)/python bench/sim.py
	$(BIN)/python bench/bus.py
	$(BIN)/python bench/sweep.py
	$(BIN)/python bench/firmware.py
	$(BIN)/python bench/loop.py

firmware:
	$(MAKE) -C firmware BOARD=lpc1752
	$(MAKE) -C firmware BOARD=mps2_an385

clean:
	rm -rf build out *.egg-info hexapod/_core.c hexapod/*.so dist
	$(MAKE) -C firmware clean

# mutation testing (not part of every run; docs/testing.md): score and survivors
mutate: setup-test
	$(BIN)/python tools/mutate.py
