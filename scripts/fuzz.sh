#!/usr/bin/env bash
# make fuzz: the libFuzzer harnesses of fuzz/, built with clang, libFuzzer,
# ASan and UBSan in build-fuzz/, each run for a bounded time on a corpus of
# its inputs from the tree (scenarios/*.toml for the scenario loader,
# scenarios/profiles/*.csv for the profile reader, none for the C interface's
# sequences of calls) and the regression inputs of fuzz/corpus/<harness>/
# (docs/testing.md). A crash, a sanitizer report, a leak, a timeout or an
# input that exhausts the memory fails the run, and the input is kept in
# build-fuzz/findings/ to be turned into a regression entry.
# The seed is fixed (FUZZ_SEED, default 1), so that CI explores the same
# inputs every time and a finding reproduces; another seed explores others.
#   usage: bash scripts/fuzz.sh [BUILD_DIR] [SECONDS per harness] [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
build=${1:-build-fuzz}
seconds=${2:-60}
jobs=${3:-$(nproc)}
seed=${FUZZ_SEED:-1}
bash scripts/install-deps.sh --tools

# -gline-tables-only: a finding needs file and line, not full debug info.
flags="-O1 -gline-tables-only -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all"
# A unity build, as make sanitize's.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_UNITY_BUILD=ON -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DKEEPOUT_BUILD_TESTS=OFF -DKEEPOUT_BUILD_BENCH=OFF -DKEEPOUT_BUILD_APPS=OFF -DKEEPOUT_BUILD_PYTHON=OFF \
  -DKEEPOUT_BUILD_FUZZ=ON > /dev/null
cmake --build "$build" -j"$jobs" --target keepout_fuzz_scenario keepout_fuzz_profile keepout_fuzz_capi

findings="$(cd "$build" && pwd)/findings"
mkdir -p "$findings"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
run() {  # run HARNESS SEEDS...: the corpus is a scratch copy, so the fuzzer's new inputs stay out of the tree
  local harness=$1 corpus
  shift
  corpus=$(mktemp -d)
  trap 'rm -rf "$corpus"' RETURN
  [ $# -eq 0 ] || cp "$@" "$corpus"/
  if compgen -G "$src/fuzz/corpus/$harness/*" > /dev/null; then cp "$src"/fuzz/corpus/"$harness"/* "$corpus"/; fi
  echo "== fuzz $harness for $seconds s on $(ls "$corpus" | wc -l) seed inputs"
  "$build/fuzz/keepout_fuzz_$harness" -seed="$seed" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -print_final_stats=1 -artifact_prefix="$findings/$harness-" "$corpus"
}
# The harnesses $jobs at a time (a harness is one process, one core); each
# one's output is printed when it has ended, and any failure fails the run.
logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT
harnesses=(scenario profile capi)
seeds() {
  case "$1" in
    scenario) echo "$src"/scenarios/*.toml ;;
    profile) echo "$src"/scenarios/profiles/*.csv ;;
    capi) ;;  # no seed files: the inputs are call sequences
  esac
}
rc=0
pids=()
for h in "${harnesses[@]}"; do
  # shellcheck disable=SC2046 # one word per seed file
  run "$h" $(seeds "$h") > "$logs/$h" 2>&1 &
  pids+=("$!")
  if [ ${#pids[@]} -ge "$jobs" ]; then
    wait "${pids[0]}" || rc=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || rc=1; done
for h in "${harnesses[@]}"; do cat "$logs/$h"; done
exit "$rc"
