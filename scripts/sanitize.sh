#!/usr/bin/env bash
# make sanitize: the whole test suite (C++, CLI, Python, package) built with
# clang's AddressSanitizer and UndefinedBehaviorSanitizer, in build-sanitize/.
# Any report fails the run: UBSan does not recover, ASan stops at the first
# error, and LeakSanitizer checks every C++ process (docs/testing.md).
#   usage: bash scripts/sanitize.sh [BUILD_DIR] [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-sanitize}
jobs=${2:-$(nproc)}
bash scripts/install-deps.sh --tools

# The shared runtime: the Python extension is loaded into an interpreter that
# was not built with ASan, so the runtime is preloaded there, and every
# sanitized executable uses the same shared copy (-shared-libasan).
runtime=$(clang++ -print-file-name=libclang_rt.asan-x86_64.so)
[ -f "$runtime" ] || { echo "keepout: error: clang's ASan runtime not found ($runtime)" >&2; exit 1; }
# -gline-tables-only: the reports need file and line, not full debug info,
# which costs build time.
flags="-O1 -gline-tables-only -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all"
link="-fsanitize=address,undefined -shared-libasan -Wl,-rpath,$(dirname "$runtime")"

# Build type "Sanitize" adds no flags of its own, so NDEBUG stays unset and
# the debug asserts of the hot math are checked too.
# A unity build (every target's sources in batches of 8) halves the build
# here; clang compiles the batches without a warning (docs/testing.md).
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_UNITY_BUILD=ON \
  -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_COMPILER=clang -DCMAKE_C_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="$link" -DCMAKE_SHARED_LINKER_FLAGS="$link" -DCMAKE_MODULE_LINKER_FLAGS="$link" \
  -DKEEPOUT_BUILD_BENCH=OFF -DKEEPOUT_TEST_PRELOAD="$runtime" \
  -DPython_EXECUTABLE=/usr/bin/python3 > /dev/null
cmake --build "$build" -j"$jobs"
export ASAN_OPTIONS=abort_on_error=1:detect_stack_use_after_return=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Left to make test (docs/testing.md, "make sanitize"): layering.check only
# compiles headers, so sanitizers add nothing to it (two minutes here); the
# statistical campaigns repeat 100 to 1000 times runs whose code the
# StepLoop cases and the shorter campaigns (SafetyFilter.*, Constraints.
# ACampaignReportsEachConstraint, SkyRun.*, SkyCampaign.*, and BackupSim's
# single runs) run here (27 minutes here, before SkyLaws' 2000 runs were
# added); flight.*
# cross-compile with their own toolchains, where no sanitizer is (make flight).
skip='^(layering\.check|SafetyFilter\.Campaign200RunsAt1NmKeepsEveryViableStart|SafetyFilter\.WheelCampaignsKeepEveryViableStart'
skip+='|Constraints\.AThousandRunsKeepEveryPair|Constraints\.AnOrbitCampaignWithTurningAxesKeepsEveryPair'
skip+='|Constraints\.TheSafetyFilterKeepsEveryPairUnderATorqueLimit|Profile\.ACampaignOnTheImportedScanKeepsEveryMargin'
skip+='|SkyLaws\.TrackingKeepsEveryMovingConeInTheDayCampaignAndTheLawWithoutDPsiDtDoesNot'
skip+='|BackupSim\.ACampaignWithADispersedEpochKeepsEveryViableStart'
skip+='|flight\..*)$'
cd "$build" && ctest --output-on-failure -j"$jobs" -E "$skip"
