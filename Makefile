# Entry points used by the README. Each installs what is missing, configures and builds first.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: deps configure build test demo studio model ablations clean

deps:
	./scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

demo: build
	./scripts/demo.sh $(BUILD)

# The authoring app with the shipped model; without a display it runs headless and writes a
# screenshot (scripts/studio.sh).
studio: build
	./scripts/studio.sh $(BUILD)

# Trains the shipped models from scratch (1 h 57 min on 2 cores, measured in docs/RESULTS.md):
# scripts/train_default_model.sh.
model: build
	./scripts/train_default_model.sh $(BUILD)

# The ablation table (issue 6): each part switched off, trained from the shipped bundle, then
# evaluated; GEN_STEPS=1000 for a matched shorter budget (scripts/train_ablations.sh).
ablations: build
	./scripts/train_ablations.sh $(BUILD)

clean:
	rm -rf $(BUILD)
