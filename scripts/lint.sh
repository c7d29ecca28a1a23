#!/usr/bin/env bash
# make lint: three checks, each with zero findings (docs/testing.md, "make
# lint"):
#   1. the sizes: no function over 100 lines, no file over 600, in src/,
#      include/ and apps/ (scripts/check_sizes.py says how it counts);
#   2. cppcheck (Debian's) over every C and C++ source. Its checks: warning,
# performance, portability and style, less the two below, each for its reason.
#   useStlAlgorithm         the loops of the math read as their equations; an
#                           algorithm call would hide the index the paper uses
#   constParameterCallback  Google Benchmark fixes its callbacks' signature
# A finding that is wrong is suppressed at its line with
# "// cppcheck-suppress <id> ; <why>", never file-wide.
#   3. clang-tidy (Debian's clang-tidy 14) over the library and the CLI,
#      with the checks of .clang-tidy (scripts/tidy.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh --tools
jobs=${JOBS:-$(nproc)}

/usr/bin/python3 scripts/check_sizes.py src include apps
echo "sizes: no function over 100 lines, no file over 600"

# The language follows the extension: the C99 tests of the C interface
# (tests/capi/*.c, the package's consumer) are checked as C.
cppcheck --quiet --std=c++20 --std=c99 --library=googletest --inline-suppr --error-exitcode=1 \
  --enable=warning,performance,portability,style \
  --suppress=useStlAlgorithm --suppress=constParameterCallback:bench/* \
  -I include -I src/io -I python/keepout -I tests \
  -j "$jobs" \
  src apps python/keepout fuzz tests bench
echo "cppcheck: no findings"

bash scripts/tidy.sh "$jobs"
