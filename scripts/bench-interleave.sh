#!/usr/bin/env bash
# Compares benchmark binaries in interleaved rounds (docs/performance.md).
#
#   scripts/bench-interleave.sh FILTER ROUNDS BINARY...
#
# Each round runs every binary once, in a new shuffled order, on the
# benchmarks that FILTER (a Google Benchmark regex) selects: 3 repetitions of
# at least 0.2 s each. It prints, per binary and benchmark, the smallest of
# the rounds' medians [the benchmark's unit, ns or ms]. This machine's speed
# drifts by tens of percent within minutes, so builds compare only when they
# run in turns like this; one binary's figure from another hour does not.
#
# Example: the build before a change against the current one,
#   scripts/bench-interleave.sh 'BM_ControlUpdate_Example2$' 4 /tmp/before_bench build/bench/keepout_bench
set -euo pipefail

if [[ $# -lt 3 ]]; then
  echo "usage: scripts/bench-interleave.sh FILTER ROUNDS BINARY..." >&2
  exit 2
fi
filter=$1
rounds=$2
shift 2
if ! [[ $rounds =~ ^[1-9][0-9]*$ ]]; then
  echo "scripts/bench-interleave.sh: ROUNDS = '$rounds': must be a whole number >= 1" >&2
  exit 2
fi
for b in "$@"; do
  if [[ ! -x $b ]]; then
    echo "scripts/bench-interleave.sh: BINARY '$b' is not an executable file" >&2
    exit 2
  fi
done

medians=$(
  for ((r = 0; r < rounds; ++r)); do
    mapfile -t order < <(printf '%s\n' "$@" | shuf)
    for b in "${order[@]}"; do
      "$b" --benchmark_filter="$filter" --benchmark_min_time=0.2 --benchmark_repetitions=3 \
        --benchmark_report_aggregates_only=true 2>/dev/null |
        awk -v bin="$b" '$1 ~ /_median$/ { sub(/_median$/, "", $1); print bin, $1, $2, $3 }'
    done
  done
) || {
  echo "scripts/bench-interleave.sh: a benchmark binary failed; run it alone with --benchmark_filter='$filter' to see why" >&2
  exit 1
}
if [[ -z $medians ]]; then
  echo "scripts/bench-interleave.sh: FILTER = '$filter' matches no benchmark (list them with --benchmark_list_tests)" >&2
  exit 2
fi
awk '{ k = $1 " " $2; if (!(k in m) || $3 + 0 < m[k] + 0) { m[k] = $3; u[k] = $4 } }
     END { for (k in m) print k, m[k], u[k] }' <<<"$medians" | sort -k2,2 -k1,1
