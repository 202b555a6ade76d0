# matchlab: `make run` sets everything up and serves the dashboard; `make test` runs every test.
PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin
SHARED ?= ../shared
SUDO   := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
APT_PACKAGES = chromium postgresql fonts-dejavu-core

.PHONY: run test setup system-deps bench proto clean tour

$(BIN)/.installed: pyproject.toml setup.py
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@

setup: $(BIN)/.installed

# Debian packages the tests drive for real: headless Chromium (browser tests) and PostgreSQL.
system-deps:
	@missing=""; for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then echo "installing:$$missing"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; fi

run: setup
	$(BIN)/matchlab migrate
	@if [ -d "$(SHARED)/data/rcg" ]; then $(BIN)/matchlab import "$(SHARED)/data/rcg"; fi
	$(BIN)/matchlab serve

test: setup system-deps
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q

bench: setup
	@for b in benchmarks/*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

# Every page of a freshly served instance in headless Chromium: screenshots to docs/img, and a
# failure on any console error (benchmarks/tour.py; TOUR_ARGS="--url http://HOST:PORT" for a running one).
tour: setup
	$(BIN)/python benchmarks/tour.py $(TOUR_ARGS)

# Regenerate the committed protobuf code (backend/matchlab/wire/proto/*/*_pb2.py) from the .proto files.
proto: setup
	$(BIN)/python -m matchlab.wire.proto.build

clean:
	rm -rf $(VENV) var build *.egg-info backend/*.egg-info
