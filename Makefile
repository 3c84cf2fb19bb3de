# make demo  -- create the virtualenv, install vicdata, run the main job on the embedded defaults
# make test  -- the same set-up, then the whole test suite
# VENV may point at a cached environment (CI does: see .ci/run).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
OUT ?= demo-output
export HF_HUB_OFFLINE := 1
export MUJOCO_GL := egl

.PHONY: install demo test bench clean

install:
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	@$(BIN)/python -m pip install -q --upgrade "pip>=24"
	$(BIN)/python -m pip install -q -e ".[dev]"

demo: install
	$(BIN)/vicdata rollout --policy teacher --surfaces eval-3patch --seed 0 --out $(OUT)/teacher
	$(BIN)/vicdata rollout --policy constant:0.5,0.5 --surfaces eval-3patch --seed 0 --out $(OUT)/constant-mid
	$(BIN)/vicdata generate --recipe demo-flat --out $(OUT)/datasets/demo-flat
	$(BIN)/vicdata validate $(OUT)/datasets/demo-flat
	$(BIN)/vicdata train-bc --dataset $(OUT)/datasets/demo-flat --features paper6 --out $(OUT)/models/bc-demo
	$(BIN)/vicdata rollout --policy $(OUT)/models/bc-demo --surfaces eval-3patch --seed 0 --out $(OUT)/student-demo
	$(BIN)/vicdata rollout --policy models/bc-paper6-train-flat --surfaces eval-3patch --seed 0 --out $(OUT)/student-pretrained
	$(BIN)/vicdata ingest datasets/flights-synthetic/*.mcap --out $(OUT)/datasets/flights-synthetic --overwrite
	$(BIN)/vicdata generate --recipe sim-eval-3patch --out $(OUT)/datasets/sim-eval-3patch
	$(BIN)/vicdata compare $(OUT)/datasets/sim-eval-3patch $(OUT)/datasets/flights-synthetic --out $(OUT)/compare
	@echo "demo results: $(OUT)/teacher/rollout.{parquet,png}, $(OUT)/constant-mid/rollout.{parquet,png}"
	@echo "              dataset $(OUT)/datasets/demo-flat (LeRobot v3.0; vicdata info prints its summary above)"
	@echo "              flights $(OUT)/datasets/flights-synthetic, sim vs flight $(OUT)/compare/compare.{png,md,csv}"
	@echo "              students $(OUT)/models/bc-demo (trained now), rollouts $(OUT)/student-{demo,pretrained}/"

test: install
	$(BIN)/python -m pytest -q

bench: install
	$(BIN)/python benchmarks/sim_throughput.py
	$(BIN)/python benchmarks/dataset_io.py
	$(BIN)/python benchmarks/ingest.py

clean:
	rm -rf $(OUT) .pytest_cache
