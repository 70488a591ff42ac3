# The two commands of README.md: `make run` and `make test`.
# Both create the virtual environment and install Kerf into it first.
PYTHON ?= python3.11
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.kerf-installed

.PHONY: run test install lint format bench clean

$(STAMP): pyproject.toml
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "make: $(PYTHON) not found; set PYTHON=/path/to/python3.11"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip setuptools wheel
	$(PY) -m pip install --quiet -e '.[dev]'
	touch $@

install: $(STAMP)

## run: the embedded default — SQLite + serverless broker + supervised worker, dashboard on :8000
run: install
	$(VENV)/bin/kerf serve --host 127.0.0.1 --port 8000

## test: lint, then every test (unit, PostgreSQL/Redis integration, browser)
test: install
	bash tests/run.sh

lint: install
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

format: install
	$(VENV)/bin/ruff format .
	$(VENV)/bin/ruff check --fix .

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache test-artifacts
