# Two commands do all set-up: `make demo` and `make test` each create .venv and install everything.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# DDS traffic stays on this machine, on a private domain.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export ROS_DOMAIN_ID ?= 77

.PHONY: venv test demo figures bench clean

venv: $(STAMP)

$(STAMP): requirements.txt setup.py package.xml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -c 'import sys; assert sys.version_info[:2] == (3, 11), sys.version' || \
	  { echo "make: the venv needs Python 3.11 (set PYTHON=/path/to/python3.11)"; exit 1; }
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -r requirements.txt
	$(BIN)/pip install --quiet --no-deps -e .
	touch $@

test: $(STAMP)
	$(BIN)/python -m pytest -q test

demo: $(STAMP)
	$(BIN)/tiltrotor trim --speed 44 --flight-path-angle 8 --nacelle 70 --acceleration 0.2
	$(BIN)/tiltrotor power-curve --out out/demo
	$(BIN)/tiltrotor solve cto --out out/demo
	$(BIN)/tiltrotor solve rto --out out/demo

figures: $(STAMP)
	$(BIN)/tiltrotor fit-figures --out docs/figures
	$(BIN)/tiltrotor power-curve --weight 13000 --out docs/figures

clean:
	rm -rf $(VENV) out build *.egg-info

bench: $(STAMP)
	cd bench && ../$(BIN)/python run_all.py
