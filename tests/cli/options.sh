#!/usr/bin/env bash
# Options are parsed like keys (issue 38, "Options parsed like keys"; the
# limits in include/keepout/limits.hpp): a value outside its range is
# refused before any work, exit code 2, one line on stderr with keepout's
# prefix that names the option, and nothing written. The reproducers of
# issue 38's table, #2, #3, #9, #16 and #17, each kept here.
#   usage: bash tests/cli/options.sh <keepout binary> <source dir>
set -u

bin=$1
src=$2
E1="$src/scenarios/example1.toml"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=lib/record.sh
. "$(dirname "$0")/lib/record.sh"
# shellcheck source=lib/refused.sh
. "$(dirname "$0")/lib/refused.sh"

# prefixed NAME CMD...: the refusal's one line starts with keepout's own prefix.
prefixed() {
  local name=$1
  shift
  "$bin" "$@" >/dev/null 2>"$tmp/stderr"
  if head -n 1 "$tmp/stderr" | grep -q '^keepout: error: '; then
    record "$name" ok ""
  else
    record "$name" fail "no 'keepout: error: ' prefix: $(head -c 300 "$tmp/stderr")"
  fi
}

# #9: parser errors, one line with the prefix.
refused "runs_not_a_number" "--runs" "$tmp/mc" montecarlo "$E1" --runs abc -o "$tmp/mc"
prefixed "runs_not_a_number_prefix" montecarlo "$E1" --runs abc -o "$tmp/mc"
refused "unknown_option" "--bogus" "$tmp/sim" simulate "$E1" --bogus -o "$tmp/sim"
prefixed "unknown_option_prefix" simulate "$E1" --bogus -o "$tmp/sim"
refused "starts_too_large_for_its_type" "--starts" "" certify "$E1" --starts 100000000000
refused "missing_required_option" "--runs" "$tmp/mc" montecarlo "$E1" -o "$tmp/mc"
# #3: counts that would exhaust the memory, refused before anything is allocated.
refused "montecarlo_runs_1e12" "--runs = 1000000000000" "$tmp/mc" montecarlo "$E1" --runs 1000000000000 -o "$tmp/mc"
refused "montecarlo_runs_zero" "--runs = 0" "$tmp/mc" montecarlo "$E1" --runs 0 -o "$tmp/mc"
refused "sweep_runs_1e9" "--runs = 1000000000" "$tmp/sw" sweep "$E1" --set 'controller.alpha=10,20' \
  --runs 1000000000 -o "$tmp/sw"
# #16: a grid of 10^6 points.
v=$(seq -s, 1 100)
refused "sweep_grid_1e6_points" "more than 100000 points" "$tmp/sw" sweep "$E1" --set "controller.alpha=$v" \
  --set "controller.beta3=$v" --set "controller.beta4=$v" -o "$tmp/sw"
# #2 and threads: a negative count is refused; a huge one is capped at the runs.
refused "threads_negative" "--threads = -3" "$tmp/mc" montecarlo "$E1" --runs 2 --threads -3 -o "$tmp/mc"
if "$bin" montecarlo "$E1" --runs 2 --threads 40000 --set simulation.duration=1 -o "$tmp/cap" >"$tmp/stdout" 2>/dev/null &&
  grep -q "(seed 1, 2 threads" "$tmp/stdout"; then
  record "threads_40000_capped_at_the_runs" ok ""
else
  record "threads_40000_capped_at_the_runs" fail "$(head -c 300 "$tmp/stdout")"
fi
# #17: seeds are 0 .. 2^64 - 1, without a wrap.
refused "seed_negative" "--seed" "$tmp/mc" montecarlo "$E1" --runs 2 --seed -1 -o "$tmp/mc"
refused "seed_2_64" "--seed" "$tmp/mc" montecarlo "$E1" --runs 2 --seed 18446744073709551616 -o "$tmp/mc"
refused "seed_not_whole" "--seed" "$tmp/sim" simulate "$E1" --mc-run 0 --seed 1.5 -o "$tmp/sim"
refused "certify_seed_negative" "--seed" "" certify "$E1" --seed -7
if "$bin" montecarlo "$E1" --runs 1 --seed 18446744073709551615 --set simulation.duration=1 -o "$tmp/max" \
  >"$tmp/stdout" 2>/dev/null && grep -q "seed 18446744073709551615" "$tmp/stdout"; then
  record "seed_2_64_minus_1_accepted" ok ""
else
  record "seed_2_64_minus_1_accepted" fail "$(head -c 300 "$tmp/stdout")"
fi
# #17: --mc-run >= 0 (it ran the nominal), certify's clearance finite and in range.
refused "mc_run_negative" "--mc-run" "$tmp/sim" simulate "$E1" --mc-run -5 -o "$tmp/sim"
refused "certify_delta_inf" "--delta = inf" "" certify "$E1" --delta inf
refused "certify_delta_nan" "--delta = nan" "" certify "$E1" --delta nan
refused "certify_clearance_1e308" "--clearance-deg = 1e+308" "" certify "$E1" --clearance-deg 1e308
refused "certify_clearance_past_180" "widened by it reaches 180 deg" "" certify "$E1" --clearance-deg 170

finish
