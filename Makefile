# Front door.  `make figures` and `make test` work on a fresh machine: they set up
# .venv (pinned packages) and a working libLLVM first (pipeline/build/bootstrap.sh).
PYTHON  := .venv/bin/python
STAMP   := .venv/.installed
QUALITY ?= final
FIG     ?=
ARGS    ?=

.PHONY: help setup figures test unit diff update-refs bench lint clean

help:
	@echo "make figures [FIG=part1/euler_axis] [QUALITY=ci|draft|final]   render what is stale"
	@echo "make test                                                      unit tests + image diffs (sets up .venv)"
	@echo "make diff | make update-refs [FIG=...]                         image regression / accept references"
	@echo "make bench                                                     benchmarks (algebra, render, build)"
	@echo "make lint | make clean | make setup"

setup: $(STAMP)

$(STAMP): requirements.lock pyproject.toml pipeline/build/bootstrap.sh
	@bash pipeline/build/bootstrap.sh

figures: $(STAMP)
	@$(PYTHON) -m pipeline build $(FIG) --quality $(QUALITY) $(ARGS)

# The whole suite: unit tests, then every figure rendered at the ci preset and
# compared with tests/reference (report: figures/diff/index.html).
test:
	@bash pipeline/build/test.sh

unit: $(STAMP)
	@$(PYTHON) -m pytest -q tests

diff: $(STAMP)
	@$(PYTHON) -m pipeline diff $(FIG)

# Accept the current ci renders as references (all, or FIG=part1/euler_axis).
update-refs: $(STAMP)
	@$(PYTHON) -m pipeline update-refs $(FIG)

bench: $(STAMP)
	@$(PYTHON) bench/bench_algebra.py
	@$(PYTHON) bench/bench_render.py
	@$(PYTHON) bench/bench_build.py

lint: $(STAMP)
	@$(PYTHON) -m ruff check .

clean:
	@[ -x $(PYTHON) ] && $(PYTHON) -m pipeline clean || rm -rf figures/ci figures/draft figures/final
