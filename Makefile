# keepout: the two README commands, `make demo` and `make test`, plus helpers.
# Each target installs missing Debian packages first (scripts/install-deps.sh),
# and `build` links the Python package of the build into /usr/bin/python3's
# site-packages (a .pth file), so `import keepout` works from any directory.

BUILD   ?= build
PYTHON  := /usr/bin/python3
JOBS    ?= $(shell nproc)
KEEPOUT := $(BUILD)/keepout
DEMO_SCENARIOS := example1 example1_unconstrained example2 example2_unconstrained

.PHONY: all deps configure build python-link demo test bench install clean sanitize fuzz lint flight

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=$(PYTHON) > /dev/null

build: configure
	@cmake --build $(BUILD) -j$(JOBS)
	@$(MAKE) --no-print-directory python-link

# keepout-build.pth in the interpreter's site-packages (user site when not root).
python-link:
	@bash scripts/link-python.sh $(PYTHON) $(abspath $(BUILD))/python

demo: build
	@for s in $(DEMO_SCENARIOS); do \
	  echo "== keepout simulate scenarios/$$s.toml -o out/$$s"; \
	  $(KEEPOUT) simulate scenarios/$$s.toml -o out/$$s || exit 1; \
	done
	@for e in 1 2; do \
	  $(KEEPOUT) plot out/example$$e out/example$${e}_unconstrained -o out/example$$e.png || exit 1; \
	done
	@echo
	@$(KEEPOUT) report $(addprefix out/,$(DEMO_SCENARIOS))

test: build
	@cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

# The analysis targets (docs/testing.md); each installs clang, clang-tidy and cppcheck when missing.
# sanitize: every test under clang's ASan and UBSan, in build-sanitize/ (scripts/sanitize.sh).
sanitize:
	@bash scripts/sanitize.sh build-sanitize $(JOBS)

# fuzz: each libFuzzer harness of fuzz/ for FUZZ_SECONDS on scenarios/ and fuzz/corpus/ (scripts/fuzz.sh).
FUZZ_SECONDS ?= 60
fuzz:
	@bash scripts/fuzz.sh build-fuzz $(FUZZ_SECONDS) $(JOBS)

# flight: the control layer and the C interface on the flight processors (docs/c_api.md, "Flight builds"):
# a Cortex-M7 bare-metal image in float, checked for heap and exception symbols, with its sizes and stack
# depths; the C interface's test on aarch64 under qemu against this build's x86 torques. Installs the cross
# toolchains (scripts/install-deps.sh --flight). Builds only the reference writer here, not the Python link.
flight: configure
	@bash scripts/install-deps.sh --flight
	@cmake --build $(BUILD) -j$(JOBS) --target keepout_capi_reference
	@JOBS=$(JOBS) bash scripts/flight.sh all $(abspath $(BUILD))

# lint: cppcheck over every C++ source, zero findings (scripts/lint.sh).
lint:
	@bash scripts/lint.sh

bench: build
	@$(BUILD)/bench/keepout_bench --benchmark_min_time=0.5

install: build
	@cmake --install $(BUILD) $(if $(PREFIX),--prefix $(PREFIX),)

clean:
	@rm -rf $(BUILD) build-sanitize build-fuzz build-lint out

# golden: refresh tests/golden/<scenario>.summary.json from the demo runs (test_golden.cpp; review the diff).
.PHONY: golden
golden: build
	@for s in $(DEMO_SCENARIOS); do \
	  echo "== keepout simulate scenarios/$$s.toml -o $(BUILD)/golden/$$s"; \
	  $(KEEPOUT) simulate scenarios/$$s.toml -o $(BUILD)/golden/$$s || exit 1; \
	  cp $(BUILD)/golden/$$s/summary.json tests/golden/$$s.summary.json || exit 1; \
	done

# docs-schema: regenerate the key tables of docs/scenario.md from the schema (src/io/schema.cpp; test_schema.cpp).
.PHONY: docs-schema
docs-schema: configure
	@cmake --build $(BUILD) -j$(JOBS) --target keepout_gen_schema_docs
	@$(BUILD)/tests/keepout_gen_schema_docs docs/scenario.md
