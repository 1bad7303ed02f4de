# Thin wrapper: the README's two commands. Every target first installs what is missing.
# host-debug stays a preset for developers; make test runs its assertions in host-asan (-Og, no NDEBUG).
PRESETS ?= host-release host-asan
# Cross builds for the emulated MCUs; their pil tests compare against host-release's fj-sim,
# so they run after the host presets.
TARGET_PRESETS ?= cortex-m4f cortex-m7
JOBS ?= $(shell nproc)
PYTHON ?= /usr/bin/python3
DEMO_DIR := build/demo
SIM := build/host-release/host_sim/fj-sim

.PHONY: setup setup-demo tools demo figures test build bench clean

# toolchain/setup.sh's groups: test (every tier's packages) for make test, bench and build;
# demo (fj-sim and the figures only) for make demo.
setup:
	bash toolchain/setup.sh test

setup-demo:
	bash toolchain/setup.sh demo

# The host-release build preset builds what its tiers test (make test); every tool on top.
# With only the demo's packages the tools that need a test package (fj-excite: NLopt,
# fj-identify: Ceres) are left out, and configure names each missing package.
tools:
	cmake --preset host-release
	cmake --build --preset host-release -j $(JOBS) --target fj_tools

build: setup
	@$(MAKE) --no-print-directory tools

demo: setup-demo
	@$(MAKE) --no-print-directory tools
	@mkdir -p $(DEMO_DIR)
	build/host-release/host_sim/fj-sim --scenario paper-case1 --out $(DEMO_DIR)/paper-case1
	build/host-release/host_sim/fj-sim --scenario paper-case2 --out $(DEMO_DIR)/paper-case2
	$(PYTHON) host_sim/tools/plot_figures.py $(DEMO_DIR)
	@# Serial arms from a URDF (docs/robots.md): the 7- and 3-joint arms on a C4 move.
	$(SIM) --scenario iiwa14-move --out $(DEMO_DIR)/iiwa14-passivity_based
	$(SIM) --scenario iiwa14-move --controller torque_feedback --out $(DEMO_DIR)/iiwa14-torque_feedback
	$(SIM) --scenario iiwa14-nonadaptive --out $(DEMO_DIR)/iiwa14-nonadaptive
	$(SIM) --scenario three_joint-move --out $(DEMO_DIR)/three_joint-passivity_based
	$(SIM) --scenario three_joint-move --controller torque_feedback --out $(DEMO_DIR)/three_joint-torque_feedback
	$(SIM) --scenario three_joint-nonadaptive --out $(DEMO_DIR)/three_joint-nonadaptive
	$(PYTHON) host_sim/tools/plot_robot_runs.py $(DEMO_DIR) iiwa14 \
	  passivity_based=$(DEMO_DIR)/iiwa14-passivity_based torque_feedback=$(DEMO_DIR)/iiwa14-torque_feedback \
	  nonadaptive=$(DEMO_DIR)/iiwa14-nonadaptive
	$(PYTHON) host_sim/tools/plot_robot_runs.py $(DEMO_DIR) three_joint \
	  passivity_based=$(DEMO_DIR)/three_joint-passivity_based torque_feedback=$(DEMO_DIR)/three_joint-torque_feedback \
	  nonadaptive=$(DEMO_DIR)/three_joint-nonadaptive
	@echo "demo: figures in $(DEMO_DIR)/"

test: setup
	@bash tools/run_tests.sh "$(PRESETS)" "$(TARGET_PRESETS)" $(JOBS)

# Benchmarks (docs/benchmarks.md): host micro-benchmarks, loop jitter beside
# cyclictest, fj-sim speed against numpy, and the cortex presets' instructions-per-tick, budget
# and image-against-host tests; writes
# build/bench/results.json, results.md and jitter_histograms.png (tools/bench/run_all.sh).
# A cortex preset that fails to build is recorded in build/bench/target_presets.txt and the
# report then shows the target-cost files already on disk with their write time.
BENCH_PRESETS ?= cortex-m4f cortex-m7
bench: setup
	cmake --preset host-release
	cmake --build --preset host-release -j $(JOBS) --target fj_bench fj-jitter fj-sim _flexjoint fj-excite fj-identify fj-identify-proof fj-sweep
	@mkdir -p build/bench; : > build/bench/target_presets.txt; \
	for p in $(BENCH_PRESETS); do \
	  echo "== bench: preset $$p (its whole ctest: pil, budget, bench)"; \
	  if cmake --preset $$p && cmake --build --preset $$p -j $(JOBS) && ctest --preset $$p; \
	  then echo "$$p ok" >> build/bench/target_presets.txt; \
	  else echo "$$p FAILED (configure, build or ctest; see the log above)" >> build/bench/target_presets.txt; fi; \
	done
	bash tools/bench/run_all.sh

# Refreshes the committed figures from a demo run.
figures: demo
	cp $(DEMO_DIR)/*.png docs/figures/
	cp $(DEMO_DIR)/paper-case1/summary.json docs/figures/paper-case1.summary.json
	cp $(DEMO_DIR)/paper-case2/summary.json docs/figures/paper-case2.summary.json

clean:
	rm -rf build
