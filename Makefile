# The two commands of the README: `make run` (the main job) and `make test`.
# Both build the virtual environment in .venv first, from the pinned files in this repository.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
SYSTEM_ROS := $(wildcard /opt/ros/jazzy/setup.bash)
STAMP := $(VENV)/.installed
# pip >= 25 installs the package in editable mode through PEP 660, putting the console scripts in
# .venv/bin; older pips run `setup.py develop`, which follows setup.cfg's ament script_dir instead.
PIP_VERSION := 26.3

.PHONY: run test test-fast lint bench venv clean

venv: $(STAMP)

$(STAMP): requirements.txt requirements-ros.txt constraints.txt setup.py setup.cfg
ifeq ($(SYSTEM_ROS),)
	python3 -m venv $(VENV)
	$(PY) -m pip install -q pip==$(PIP_VERSION)
	$(PY) -m pip install -q -r requirements.txt -r requirements-ros.txt -c constraints.txt
else
	# A system ROS 2 Jazzy provides rclpy and the messages: see them, do not shadow them with wheels.
	python3 -m venv --system-site-packages $(VENV)
	$(PY) -m pip install -q pip==$(PIP_VERSION)
	$(PY) -m pip install -q -r requirements.txt
endif
	$(PY) -m pip install -q --no-deps --no-build-isolation -e .
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/bearing-twin demo

test: $(STAMP)
	$(PY) -m pytest

# The loop while developing: no ROS processes, no long real-data or reproduction runs (markers in pytest.ini).
test-fast: $(STAMP)
	$(PY) -m pytest -m "not slow and not ros"

lint: $(STAMP)
	$(VENV)/bin/ruff check .

bench: $(STAMP)
	$(VENV)/bin/bearing-twin bench

clean:
	rm -rf $(VENV) build install log out

# More seeded damaged files per reader than `make test` runs (300 each there).
.PHONY: fuzz
fuzz: $(STAMP)
	BEARING_TWIN_FUZZ_CASES=3000 $(PY) -m pytest tests/test_fuzz_readers.py tests/test_corrupt_bag_experiment.py -q
