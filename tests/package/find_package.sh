#!/usr/bin/env bash
# Installs the build tree into a temporary prefix and builds a consumer
# project against it with find_package(keepout). Args: BUILD_DIR SOURCE_DIR.
set -euo pipefail
build=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > /dev/null
# The consumer uses the build's compiler and flags, as a real one must (a
# sanitized build's libraries need the sanitizer's flags at link time).
cache() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
cmake -S "$src/tests/package/consumer" -B "$tmp/build" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$(cache CMAKE_CXX_COMPILER)" -DCMAKE_CXX_FLAGS="$(cache CMAKE_CXX_FLAGS)" \
  -DCMAKE_C_COMPILER="$(cache CMAKE_C_COMPILER)" -DCMAKE_C_FLAGS="$(cache CMAKE_C_FLAGS)" \
  -DCMAKE_EXE_LINKER_FLAGS="$(cache CMAKE_EXE_LINKER_FLAGS)" > /dev/null
cmake --build "$tmp/build" > /dev/null
"$tmp/build/consumer"
"$tmp/build/consumer_c"

# The installed CLI carries no path of the build or source tree, and finds the
# figures tool where it was installed (no PYTHONPATH, no KEEPOUT_PYTHONPATH).
# A sanitizer build (make sanitize) is exempt from the first: its reports
# name source files, so the sanitizers embed their paths.
cli="$tmp/prefix/bin/keepout"
trees=("$(cd "$build" && pwd)" "$(cd "$src" && pwd)")
[ "$(cache CMAKE_BUILD_TYPE)" = Sanitize ] && trees=()
for tree in "${trees[@]}"; do
  if grep -aq -- "$tree" "$cli"; then
    echo "FAIL: the installed keepout contains the path $tree" >&2
    exit 1
  fi
done
if [ -e "$tmp/prefix/lib/keepout/python/keepout/plot.py" ]; then
  # Under make sanitize the figures tool's Python loads the sanitized
  # extension, so the runtime is preloaded there (KEEPOUT_TEST_PRELOAD).
  preload=()
  runtime=$(cache KEEPOUT_TEST_PRELOAD)
  [ -n "$runtime" ] && preload=("LD_PRELOAD=$runtime" "ASAN_OPTIONS=detect_leaks=0")
  out=$(cd "$tmp" && env -u PYTHONPATH -u KEEPOUT_PYTHONPATH "${preload[@]}" "$cli" plot --help 2>&1) || {
    echo "FAIL: the installed 'keepout plot --help' failed: $out" >&2
    exit 1
  }
  case "$out" in
    *usage:*) ;;
    *) echo "FAIL: the installed 'keepout plot --help' printed no usage: $out" >&2; exit 1 ;;
  esac
fi
echo "installed CLI: no build-tree path; figures tool found in the install"
