# The two commands of the README:
#   make demo   set everything up, run the main job, print where its outputs are
#   make test   set everything up, run ruff, mypy and the test suite
# Set-up is idempotent: a stamp file remembers the installed state of pyproject.toml.

PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
SYSTEM_PACKAGES := libusb-1.0-0 graphviz
# The CPU build of torch: a local wheel where pip's find-links offer one, else PyTorch's CPU index.
TORCH_CPU_WHEEL := $(firstword $(wildcard $(addsuffix /torch-*+cpu-cp311-*.whl,$(subst :, ,$(PIP_FIND_LINKS)) /opt/wheels)))
TORCH_CPU_INDEX := https://download.pytorch.org/whl/cpu

.PHONY: demo test lint typecheck pytest docs system venv clean

demo: venv
	$(BIN)/clutterbt run find_in_bin --backend sim --seed 2 --set "target={model: 1}" --out runs/find_in_bin
	@echo "demo outputs: runs/find_in_bin (report.html first; events.jsonl, summary.json, tree.svg/png, artifacts/)"

test: venv lint typecheck pytest

lint: venv
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

typecheck: venv
	$(BIN)/mypy

pytest: venv
	$(BIN)/pytest

docs: venv
	$(BIN)/clutterbt nodes --markdown -o docs/nodes.md
	$(BIN)/clutterbt architecture --dot docs/architecture.dot --svg docs/architecture.svg

venv: system $(STAMP)

system:
	@missing=""; for p in $(SYSTEM_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = "0" ]; then \
	    echo "installing system packages:$$missing"; \
	    DEBIAN_FRONTEND=noninteractive apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
	  else \
	    echo "clutterbt needs system packages:$$missing"; \
	    echo "run: sudo apt-get install -y$$missing"; exit 1; \
	  fi; \
	fi

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	@if $(BIN)/python -c "import torch" 2>/dev/null; then echo "torch already installed"; \
	elif [ -n "$(TORCH_CPU_WHEEL)" ]; then $(BIN)/python -m pip install --quiet "$(TORCH_CPU_WHEEL)"; \
	else $(BIN)/python -m pip install --quiet torch --index-url $(TORCH_CPU_INDEX); fi
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

clean:
	rm -rf $(VENV) runs build *.egg-info
