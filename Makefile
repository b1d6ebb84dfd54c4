# Front door.  `make figures` and `make test` work on a fresh machine: they set up
# .venv (pinned packages) and a working libLLVM first (scripts/bootstrap.sh).
PYTHON  := .venv/bin/python
STAMP   := .venv/.installed
QUALITY ?= final
FIG     ?=
ARGS    ?=
WORKERS ?=
SCHEDULER ?=
# --workers N: a local Dask cluster of N processes; --scheduler ADDR: a running one (README, 'Distributed builds')
CLUSTER := $(if $(WORKERS),--workers $(WORKERS)) $(if $(SCHEDULER),--scheduler $(SCHEDULER))

.PHONY: help setup figures deck deck-pdf test unit diff update-refs bench bench-peer bench-clean lint clean

help:
	@echo "make figures [FIG=part1/euler_axis] [QUALITY=ci|draft|final]   render what is stale"
	@echo "  ... [WORKERS=2 | SCHEDULER=tcp://host:8786]                   on a Dask cluster (figures and deck)"
	@echo "make deck [QUALITY=ci|draft|final] [ARGS='--parts 1']             slide deck: figures/deck/index.html"
	@echo "make deck-pdf [QUALITY=...] [HANDOUT=1]                        ... and figures/deck/deck.pdf (+ deck-handout.pdf)"
	@echo "make test                                                      unit tests + image diffs (sets up .venv)"
	@echo "make diff | make update-refs [FIG=...]                         image regression / accept references"
	@echo "make bench                                                     benchmarks (algebra, render, build, deck, animation, dask)"
	@echo "make bench-peer [ARGS=...]                                     time to a clean slide vs Blender Cycles (own venv)"
	@echo "make bench-clean [ARGS='--quality draft']                      every still's FLIP at its preset (clean <= 0.02)"
	@echo "make lint | make clean | make setup"

setup: $(STAMP)

$(STAMP): requirements.lock pyproject.toml scripts/bootstrap.sh
	@bash scripts/bootstrap.sh

figures: $(STAMP)
	@$(PYTHON) -m pipeline build $(FIG) --quality $(QUALITY) $(CLUSTER) $(ARGS)

# The slide deck: scenes/partN.md -> figures/deck/index.html (offline HTML), building the
# figures it needs through the cache (QUALITY=ci for a quick deck; syntax: pipeline/deck/README.md).
# deck-pdf also prints figures/deck/deck.pdf with headless Chromium: bootstrap.sh installs
# Debian's chromium where it runs as root with apt, and says what is missing otherwise.
deck: $(STAMP)
	@$(PYTHON) -m pipeline deck --quality $(QUALITY) $(CLUSTER) $(ARGS)

deck-pdf: $(STAMP)
	@bash scripts/bootstrap.sh
	@$(PYTHON) -m pipeline deck --quality $(QUALITY) --pdf $(if $(HANDOUT),--handout) $(CLUSTER) $(ARGS)

# The whole suite: unit tests, then every figure rendered at the ci preset and
# compared with tests/reference (report: figures/diff/index.html).
test:
	@bash scripts/test.sh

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
	@$(PYTHON) bench/bench_render.py --figure 'part1/frames_2d#2' --figure 'part1/euler_axis#3'
	@$(PYTHON) bench/bench_build.py
	@$(PYTHON) bench/bench_deck.py
	@$(PYTHON) bench/bench_anim.py
	@$(PYTHON) bench/bench_dask.py

# The peer bench: the project's renderer against Blender Cycles on the same scene.  `bpy` lives in
# its own venv (.venv-peer, pinned in bench/peer/requirements.txt): never needed by figures or tests.
PEER_STAMP := .venv-peer/.installed
$(PEER_STAMP): bench/peer/requirements.txt
	@test -x .venv-peer/bin/python || python3 -m venv .venv-peer
	@.venv-peer/bin/python -m pip install -q --disable-pip-version-check -r bench/peer/requirements.txt
	@touch $@

bench-peer: $(STAMP) $(PEER_STAMP)
	@$(PYTHON) bench/bench_peer.py $(ARGS)

# Every still at a preset against its converged reference (long: references are cached; ARGS e.g.
# "--quality draft --figure 'part2/*'" or "--jobs-of 1/4").
bench-clean: $(STAMP)
	@$(PYTHON) bench/bench_clean.py $(ARGS)

lint: $(STAMP)
	@$(PYTHON) -m ruff check .

clean:
	@if [ -x $(PYTHON) ]; then $(PYTHON) -m pipeline clean; else echo "no .venv, so nothing was rendered here: nothing to clean"; fi
