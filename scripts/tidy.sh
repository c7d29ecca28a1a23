#!/usr/bin/env bash
# clang-tidy over the library and the CLI: every .cpp of src/ and apps/, and
# the headers they include from include/keepout, src/ and apps/ (.clang-tidy's
# HeaderFilterRegex), with the checks .clang-tidy lists and why. Zero findings
# (WarningsAsErrors). make lint's third check (scripts/lint.sh;
# docs/testing.md, "make lint").
#   scripts/tidy.sh [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${1:-$(nproc)}
# clang-tidy reads each file's own compile line (and the layers' include
# folders configure makes) from a configured build without unity batches,
# in build-lint/: configured only, never built.
cmake -S . -B build-lint -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=/usr/bin/python3 \
  -DKEEPOUT_UNITY_TARGETS=OFF -DKEEPOUT_BUILD_BENCH=OFF > /dev/null
find src apps -name '*.cpp' | sort | xargs -P "$jobs" -n 1 clang-tidy -p build-lint --quiet
echo "clang-tidy: no findings"
