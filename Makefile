# Two commands do all set-up: `make demo` and `make test` each create .venv and install everything.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PIP_STAMP := $(VENV)/.pip-installed
# every file of the interface package: a change rebuilds the messages
MSG_FILES := $(shell find msg_defs/tiltrotor_msgs)
# DDS traffic stays on this machine, on a private domain.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export ROS_DOMAIN_ID ?= 77

.PHONY: venv interfaces test demo figures docs bench clean reference-answers mutation

venv: $(STAMP)

$(PIP_STAMP): requirements.txt setup.py package.xml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -c 'import sys; assert sys.version_info[:2] == (3, 11), sys.version' || \
	  { echo "make: the venv needs Python 3.11 (set PYTHON=/path/to/python3.11)"; exit 1; }
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -r requirements.txt
	$(BIN)/pip install --quiet --no-deps -e .
	touch $@

# The ROS 2 interfaces (msg_defs/tiltrotor_msgs), built with CMake and installed into the venv;
# the script installs the build wheels it needs (msg_defs/README.md).
$(STAMP): $(PIP_STAMP) msg_defs/build_interfaces.py $(MSG_FILES)
	$(BIN)/python msg_defs/build_interfaces.py
	touch $@

# rebuild the interfaces whatever the stamps say
interfaces: $(PIP_STAMP)
	$(BIN)/python msg_defs/build_interfaces.py
	touch $(STAMP)

# the tests on TEST_JOBS workers (pytest-xdist), each test file on one worker (its module fixtures start once)
TEST_JOBS ?= 2
test: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_JOBS) --dist loadfile test

# The ROS 2 scenario: simulator, advisor and recorder nodes as processes, an engine failure at 10 ft;
# the bag goes to bags/, the logs, timeline (demo.json) and figure (demo.png) to out/demo/.
demo: $(STAMP)
	$(BIN)/tiltrotor demo --out out/demo

# The tables of docs/ that come from measured JSON in bench/, rewritten between their markers (bench/doc_tables.py);
# test/test_doc_tables.py fails when one is stale.
docs: $(PIP_STAMP)
	$(BIN)/python bench/doc_tables.py

figures: $(STAMP)
	$(BIN)/tiltrotor fit-figures --out docs/figures
	$(BIN)/tiltrotor power-curve --weight 13000 --nacelle 90 75 60 30 0 --out docs/figures

# Compute the reference answers and print every difference from test/reference_answers.json;
# `make reference-answers UPDATE=1` also writes them (only for a change of the model that is meant).
reference-answers: $(STAMP)
	$(BIN)/python test/reference_answers.py $(if $(UPDATE),--update) $(if $(REASON),--reason "$(REASON)")

clean:
	rm -rf $(VENV) out build *.egg-info

bench: $(STAMP)
	cd bench && ../$(BIN)/python run_all.py

# Mutation testing of the model and optimal-control core (hours; not part of CI): bench/mutation_results.json,
# the figures in docs/testing.md.  cosmic-ray is installed here only.
mutation: $(STAMP)
	$(BIN)/pip install --quiet "cosmic-ray>=8.4"
	$(BIN)/python bench/mutation.py
