# The two set-up commands of the README: `make run` (main job) and `make test` (tests).
# Each creates .venv and installs what it needs when missing.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test lint venv clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

venv: $(STAMP)

run: $(STAMP)
	$(BIN)/robocheck run

# pytest's exit code 5 (no tests collected) is turned into a failure: an empty run proves nothing.
test: $(STAMP)
	@$(BIN)/python -m pytest -q $(PYTEST_ARGS); rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "make test: pytest collected no tests" >&2; exit 1; fi; exit $$rc

# ruff (style, pyproject [tool.ruff]) and mypy (types, [tool.mypy]); .ci/run calls it after the tests.
lint: $(STAMP)
	$(BIN)/ruff check refmodel adapters cases reports tests
	$(BIN)/mypy

clean:
	rm -rf $(VENV) robocheck-report
