# The two commands of the README: `make demo` and `make test`. Each sets up what is
# missing (the venv from the pinned requirements, the colcon build) and reuses it after.
PYTHON ?= python3
VENV := .venv
ENV := tools/vla-env
SOURCES := $(shell find src -type f -not -name '*.pyc' -not -path '*/__pycache__/*')

.PHONY: demo test lint pytest build venv bench fuzz clean

demo: build
	$(ENV) python -m vla_bringup.demo $(DEMO_ARGS)

test: build lint pytest

lint: venv
	$(ENV) flake8 src test bench

pytest: build
	$(ENV) python -m pytest test -q

build: install/.stamp

venv: $(VENV)/.stamp

$(VENV)/.stamp: requirements.txt
	test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install -q --upgrade pip
	$(VENV)/bin/python -m pip install -q -r requirements.txt
	touch $@

install/.stamp: $(VENV)/.stamp $(SOURCES)
	$(ENV) colcon build --event-handlers console_direct- desktop_notification- \
	  status- terminal_title- 2>&1 | grep -v 'AMENT_PREFIX_PATH doesn.t contain' || true
	test -f install/vla_interfaces/share/vla_interfaces/package.xml
	touch $@

fuzz: build
	$(ENV) python -m vla_bringup.fuzz --sequences 100000

bench: build
	for b in bench/bench_*.py; do $(ENV) python $$b || exit 1; done

clean:
	rm -rf build install log
