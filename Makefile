# keepout: the two README commands, `make demo` and `make test`, plus helpers.
# Each target installs missing Debian packages first (scripts/install-deps.sh).

BUILD   ?= build
PYTHON  := /usr/bin/python3
JOBS    ?= $(shell nproc)
KEEPOUT := $(BUILD)/keepout
DEMO_SCENARIOS := example1 example1_unconstrained example2 example2_unconstrained

.PHONY: all deps configure build demo test bench install clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=$(PYTHON) > /dev/null

build: configure
	@cmake --build $(BUILD) -j$(JOBS)

demo: build
	@for s in $(DEMO_SCENARIOS); do \
	  echo "== keepout simulate scenarios/$$s.toml -o out/$$s"; \
	  $(KEEPOUT) simulate scenarios/$$s.toml -o out/$$s || exit 1; \
	done
	@echo
	@$(KEEPOUT) report $(addprefix out/,$(DEMO_SCENARIOS))

test: build
	@cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

bench: build
	@$(BUILD)/bench/keepout_bench --benchmark_min_time=0.5

install: build
	@cmake --install $(BUILD) $(if $(PREFIX),--prefix $(PREFIX),)

clean:
	@rm -rf $(BUILD) out
