# cogwam-rl: `make test` and `make quickstart` do all set-up on a fresh machine.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
TORCH_PIN := torch==2.14.1
export MUJOCO_GL ?= egl

.PHONY: install test test-all test-gpu quickstart lint format bench gallery experts clean

$(PY):
	$(PYTHON) -m venv $(VENV)

# torch first, pinned, so that resolving the project never pulls a second torch build.
$(STAMP): $(PY) pyproject.toml
	$(PY) -m pip install "$(TORCH_PIN)"
	$(PY) -m pip install -e ".[dev]"
	$(PY) -c "import torch, torchrl, tensordict, mujoco, dm_control, gymnasium, stable_baselines3; \
	print('torch', torch.__version__, '| torchrl', torchrl.__version__, '| mujoco', mujoco.__version__)"
	touch $(STAMP)

install: $(STAMP)

# The default suite (slow tests excluded); pytest exit code 5 ("no tests collected") is an error here.
# Tests run in TEST_WORKERS pytest-xdist processes (auto: one per core; 0: in this process), a test file
# per worker so that a module's fixtures (demonstrations, tiny trained models) are built once; every
# test itself runs single-threaded (tests/conftest.py).
TEST_WORKERS ?= auto
test: $(STAMP)
	$(PY) -m pytest -n $(TEST_WORKERS) --dist loadfile

test-all: $(STAMP)
	$(PY) -m pytest -m "" -n $(TEST_WORKERS) --dist loadfile

# On a CUDA machine: the device tests (skipped elsewhere, so a missing GPU is an error here) and the
# pretraining-step throughput of `small` on the GPU.
test-gpu: $(STAMP)
	$(PY) -c "import sys, torch; sys.exit(0 if torch.cuda.is_available() else 'test-gpu needs a CUDA GPU')"
	$(PY) -m pytest -m "" tests/test_device.py
	$(VENV)/bin/cogwam-rl bench train model=small device=cuda impls=[sdpa] blocks=4 out=runs/bench_train_gpu.json

quickstart: $(STAMP)
	$(VENV)/bin/cogwam-rl quickstart

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

format: $(STAMP)
	$(VENV)/bin/ruff format .
	$(VENV)/bin/ruff check --fix .

bench: $(STAMP)
	$(VENV)/bin/cogwam-rl bench env

gallery: $(STAMP)
	$(VENV)/bin/cogwam-rl gallery

experts: $(STAMP)
	$(VENV)/bin/cogwam-rl experts

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache *.egg-info
