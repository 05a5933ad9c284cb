# make setup: system packages when missing, a venv, editable install with test extras.
# Every target that needs the package depends on setup, so each works on a fresh clone.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
SYSTEM_PACKAGES := gcc make libode8 gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
STAMP := $(VENV)/.installed

.PHONY: setup system-packages test demo bench firmware clean

setup: $(STAMP)

system-packages:
	@missing=$$(for p in $(SYSTEM_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
		echo "installing system packages: $$missing"; \
		SUDO=$$([ "$$(id -u)" = 0 ] || echo sudo); \
		$$SUDO apt-get update -q && $$SUDO apt-get install -y -q --no-install-recommends $$missing; \
	fi

$(STAMP): pyproject.toml setup.py hexapod/_core.pyx $(wildcard csrc/*.c csrc/*.h)
	$(MAKE) system-packages
	[ -x $(BIN)/python ] || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	touch $@

test: setup
	$(BIN)/python -m pytest -q

demo: setup
	$(BIN)/hexapod walk --gait tripod --seconds 20 --out out/walk
	$(BIN)/hexapod gaits --out out/gaits

bench: setup
	$(BIN)/python bench/controller.py
	$(BIN)/python bench/sim.py
	$(BIN)/python bench/bus.py
	$(BIN)/python bench/firmware.py

firmware:
	$(MAKE) -C firmware BOARD=lpc1752
	$(MAKE) -C firmware BOARD=mps2_an385

clean:
	rm -rf build out *.egg-info hexapod/_core.c hexapod/*.so
	$(MAKE) -C firmware clean
