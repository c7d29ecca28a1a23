#!/usr/bin/env bash
# The one progress bar: simulate, montecarlo, sweep and compare draw the same
# bar with an ETA on a terminal (emulated with script(1)), and nothing when
# stderr is not a terminal. Args: KEEPOUT_BIN SOURCE_DIR.
set -u
bin="$1"; src="$2"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
pass=0; fail=0
check() { if "$@"; then pass=$((pass + 1)); echo "ok: $desc"; else fail=$((fail + 1)); echo "FAIL: $desc"; fi; }
sc="$src/scenarios/example1.toml"
if ! command -v script > /dev/null; then echo "script(1) not found: skipped"; exit 0; fi
for cmd in "simulate $sc --set simulation.duration=20 -o $tmp/s" \
           "montecarlo $sc --runs 4 --set simulation.duration=5 -o $tmp/m" \
           "sweep $sc --set controller.alpha=5,10 --set simulation.duration=5 -o $tmp/w" \
           "compare $sc --laws ftsmc,geometric-pd --set simulation.duration=2 --no-figures -o $tmp/c"; do
  out=$(script -qc "$bin $cmd > /dev/null" /dev/null | tr '\r' '\n')
  last=$(printf '%s\n' "$out" | grep '^\[#' | tail -1)
  desc="${cmd%% *} draws the bar to 100 % with its time ($last)"
  check test "${last#*100% }" != "$last" -a "${last#*done in }" != "$last"
done
"$bin" simulate "$sc" --set simulation.duration=20 -o "$tmp/s2" > /dev/null 2> "$tmp/err"
desc="no bar when stderr is not a terminal"; check test ! -s "$tmp/err" -o "$(grep -c '\[#' "$tmp/err")" -eq 0
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
