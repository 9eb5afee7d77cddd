# The two set-up commands of the README. Both create .venv on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint bench models dist figures docs clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	# the CPU build of torch first, so that stable-baselines3 does not pull a CUDA build
	$(BIN)/python -m pip install --quiet "torch==2.13.0"
	$(BIN)/python -m pip install --quiet -e ".[rl,dev,ray,docs]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/ilc-gym compare

# the layers of docs/architecture.md first (import-linter contracts in pyproject.toml), then the suite
test: $(STAMP)
	$(BIN)/lint-imports --no-cache
	MPLBACKEND=Agg $(BIN)/python -m pytest -n 2 -q

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/lint-imports --no-cache

bench: $(STAMP)
	for f in benchmarks/bench_*.py; do $(BIN)/python $$f; done

# The shipped policies (package data, loaded by name: rl:linear-ppo): train (one env process,
# 1 torch thread), say whether each is the very policy shipped (train.json's policy_sha256;
# the same machine and library versions give the same weights), keep the model and its
# config, score it on the held-out set (the summary ships with the model).
# Wall times on a shared 2-core machine: see docs/rl.md.
MODEL_FILES := model.zip config.json train.json
SHIPPED := ilc_gym/rl/models
POLICIES := linear-ppo scara-ppo arm6-ppo
models: $(STAMP)
	$(BIN)/ilc-gym train --env ILCLinearSchedule-v0 --timesteps 150000 --n-envs 1 --seed 0 \
		--checkpoint-every 10000 --out results/models/linear-ppo --force --no-tensorboard --no-progress
	$(BIN)/ilc-gym train --env ILCScaraSchedule-v0 --timesteps 90000 --n-envs 1 --seed 0 \
		--checkpoint-every 10000 --out results/models/scara-ppo --force --no-tensorboard --no-progress
	$(BIN)/ilc-gym train --env ILCArm6Schedule-v0 --timesteps 40000 --n-envs 1 --seed 0 \
		--algo-kw gamma=0.9 --algo-kw gae_lambda=0.9 \
		--checkpoint-every 5000 --out results/models/arm6-ppo --force --no-tensorboard --no-progress
	for m in $(POLICIES); do \
		$(BIN)/python -m ilc_gym.rl.digest results/models/$$m $(SHIPPED)/$$m && \
		rm -rf $(SHIPPED)/$$m && mkdir -p $(SHIPPED)/$$m && \
		(cd results/models/$$m && cp $(MODEL_FILES) $(CURDIR)/$(SHIPPED)/$$m/) && \
		MPLBACKEND=Agg $(BIN)/ilc-gym evaluate --model $(SHIPPED)/$$m --out $(SHIPPED)/$$m \
			--no-progress > $(SHIPPED)/$$m/evaluation.txt && \
		mv $(SHIPPED)/$$m/schedule.png docs/rl_$${m%-ppo}_schedule.png && \
		mv $(SHIPPED)/$$m/rms.png docs/rl_$${m%-ppo}_rms.png && \
		rm -f $(SHIPPED)/$$m/campaigns.csv $(SHIPPED)/$$m/schedules.csv; \
	done

# sdist and wheel, built from a copy of the tracked (and new, unignored) files in a scratch
# folder: nothing is written into the tree. DIST=... chooses where they land.
DIST ?= $(or $(TMPDIR),/tmp)/ilc-gym-dist
dist: $(STAMP)
	rm -rf $(DIST) && mkdir -p $(DIST)/src
	git ls-files --cached --others --exclude-standard -z | xargs -0 cp --parents -t $(DIST)/src
	$(BIN)/python -m build --outdir $(DIST) $(DIST)/src
	rm -rf $(DIST)/src
	@ls -l $(DIST)

# The figures in docs/ that examples draw (a default run of an example writes under results/).
figures: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python examples/scara_tool_path.py --out docs/scara_tool_path.png
	MPLBACKEND=Agg $(BIN)/python examples/arm6_identified.py --out docs/arm6_identified.png

# The documentation site (mkdocs-material, API reference from the docstrings), warnings fail.
SITE ?= $(or $(TMPDIR),/tmp)/ilc-gym-site
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir $(SITE)

clean:
	rm -rf $(VENV) build *.egg-info $(DIST) $(SITE)
