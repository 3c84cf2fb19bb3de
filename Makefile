# make demo  -- create the virtualenv, install vicdata, run the main job on the embedded defaults
# make test  -- the same set-up, then the whole test suite
# make fuzz  -- the property-based fuzz tests with fifty times the examples (new ones each run)
# VENV may point at a cached environment (CI does: see .ci/run).
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
OUT ?= demo-output
DEMO_PPO_STEPS ?= 32768
export HF_HUB_OFFLINE := 1
export MUJOCO_GL := egl

.PHONY: install demo demo-clock test fuzz bench clean

install:
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	@$(BIN)/python -m pip install -q --upgrade "pip>=24"
	$(BIN)/python -m pip install -q -e ".[all,dev]"

demo: demo-clock install
	$(BIN)/vicdata rollout --policy teacher --surfaces eval-3patch --seed 0 --out $(OUT)/teacher --overwrite
	$(BIN)/vicdata generate --recipe demo-all --out $(OUT)/datasets/demo-all --workers 2 --overwrite
	$(BIN)/vicdata validate $(OUT)/datasets/demo-all
	$(BIN)/vicdata train-bc --dataset $(OUT)/datasets/demo-all --features paper6-force --loss expectile --expectile 0.85,0.5 --expectile-flat 0.7,0.5 \
	    --dagger 2 --dagger-episodes 12 --out $(OUT)/models/bc-demo --overwrite
	$(BIN)/vicdata finetune --policy $(OUT)/models/bc-demo --surfaces train-flat+train-step+train-rock \
	    --steps $(DEMO_PPO_STEPS) --eval-every 8192 --eval-episodes 6 --out $(OUT)/models/ppo-demo --overwrite
	$(BIN)/vicdata eval --policies $(OUT)/models/ppo-demo --policies bc-force-all --policies teacher \
	    --policies grid --surfaces heldout-rock --episodes 4 --workers 2 --out $(OUT)/eval --overwrite
	$(BIN)/vicdata ingest datasets/flights-synthetic/*.mcap --out $(OUT)/datasets/flights-synthetic --overwrite
	$(BIN)/vicdata generate --recipe sim-eval-3patch --out $(OUT)/datasets/sim-eval-3patch --overwrite
	$(BIN)/vicdata compare $(OUT)/datasets/sim-eval-3patch $(OUT)/datasets/flights-synthetic --out $(OUT)/compare --overwrite
	@echo "demo results:"
	@echo "  evaluation on heldout-rock: $(OUT)/eval/summary.md, $(OUT)/eval/scatter.png, $(OUT)/eval/histories.png,"
	@echo "                              $(OUT)/eval/metrics.csv, rollouts $(OUT)/eval/rollouts (LeRobot v3.0)"
	@echo "  data -> student: $(OUT)/datasets/demo-all -> $(OUT)/models/bc-demo -> $(OUT)/models/ppo-demo (learning_curve.png)"
	@echo "  teacher rollout $(OUT)/teacher/rollout.{parquet,png}; flights $(OUT)/datasets/flights-synthetic;"
	@echo "  sim vs flight $(OUT)/compare/compare.{png,md,csv}"
	@echo "make demo took $$(( $$(date +%s) - $$(cat $(OUT)/.demo-start) )) s (limit 900 s)"

demo-clock:
	@mkdir -p $(OUT) && date +%s > $(OUT)/.demo-start

test: install
	$(BIN)/python -m pytest -q

fuzz: install
	VICDATA_FUZZ=1 $(BIN)/python -m pytest -q tests/test_fuzz.py

bench: install
	$(BIN)/python benchmarks/sim_throughput.py
	$(BIN)/python benchmarks/dataset_io.py
	$(BIN)/python benchmarks/scale.py
	$(BIN)/python benchmarks/ingest.py
	$(BIN)/python benchmarks/eval_throughput.py
	$(BIN)/python benchmarks/policy_latency.py
	$(BIN)/python benchmarks/quickstart.py

clean:
	rm -rf $(OUT) .pytest_cache
