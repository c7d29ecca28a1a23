#!/usr/bin/env bash
# Inputs that used to hang, overflow or die mid-run (issue 14's list) are
# refused at load: exit code 2 before a 10 s guard, exactly one line on stderr
# that names the key (or the option), and nothing written. The limits are in
# include/keepout/limits.hpp and docs/scenario.md, "Limits".
#   usage: bash tests/cli/limits.sh <keepout binary> <source dir>
set -u

bin=$1
src=$2
E1="$src/scenarios/example1.toml"
SLEW="$src/scenarios/tracking_slew.toml"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=lib/record.sh
. "$(dirname "$0")/lib/record.sh"

# shellcheck source=lib/refused.sh
. "$(dirname "$0")/lib/refused.sh"

# Both commands: simulate (with an output directory that must not appear)
# and check.
both() {
  local name=$1 key=$2 file=$3
  shift 3
  refused "$name (simulate)" "$key" "$tmp/out" simulate "$file" -o "$tmp/out" "$@"
  refused "$name (check)" "$key" "" check "$file" "$@"
}

# Hangs at load: the reference's march, the disturbance-bound sampling, the reader.
both reference_rate_1e20 "desired.omega" "$E1" --set 'desired.omega=[1e20,0,0]'
both reference_rate_1e6 "desired.omega" "$E1" --set 'desired.omega=[1e6,0,0]'
both slew_duration_1e-300 "desired.duration_s" "$SLEW" --set desired.duration_s=1e-300
both duration_1e9 "simulation.duration" "$E1" --set simulation.duration=1e9
both substeps_1e6 "simulation.substeps = 1000000" "$E1" --set simulation.substeps=1000000
refused "dev_zero (check)" "larger than 16 MiB" "" check /dev/zero
refused "dev_zero (simulate)" "larger than 16 MiB" "$tmp/out" simulate /dev/zero -o "$tmp/out"
# Undefined behaviour and runs that started and then died.
both duration_1e20 "simulation.duration" "$E1" --set simulation.duration=1e20
both no_disturbance_duration_1e9 "simulation.duration" "$E1" --set disturbance.model=none --set simulation.duration=1e9
both control_period_1e-300 "simulation.control_period = 1e-300" "$E1" --set simulation.control_period=1e-300
both trajectory_rows "simulation.output_every" "$E1" --set simulation.duration=1e5
# A wrong exit code: the half-angle underflows to 0 rad.
both half_angle_5e-324 "keep_out.0.half_angle_deg" "$E1" --set keep_out.0.half_angle_deg=5e-324
# A newline in a --set value: still one line.
both set_newline "simulation.duration" "$E1" --set $'simulation.duration=1\n2'
# A campaign's dispersed reference rate.
both desired_rate_max "montecarlo.desired_rate_max" "$E1" --set montecarlo.desired_rate_max=100

# Output directories, checked before the run.
mkdir -p "$tmp/d/summary.json"
refused "out_summary_is_a_directory" "summary.json is a directory" "$tmp/d/trajectory.csv" \
  simulate "$E1" -o "$tmp/d"
echo text >"$tmp/file"
refused "out_is_a_file" "is a file, not a directory" "" simulate "$E1" -o "$tmp/file"
refused "out_under_a_file" "is a file, so the directory cannot be made" "" simulate "$E1" -o "$tmp/file/run"
refused "montecarlo_out_is_a_file" "is a file, not a directory" "" montecarlo "$E1" --runs 2 -o "$tmp/file"
mkdir -p "$tmp/m/runs.csv"
refused "montecarlo_runs_is_a_directory" "runs.csv is a directory" "$tmp/m/summary.json" \
  montecarlo "$E1" --runs 2 -o "$tmp/m"

# The limits are not too tight: a long run with a coarse output, and a slow
# reference, load.
if timeout 10 "$bin" check "$E1" --set simulation.duration=1e6 --set simulation.output_every=1000 >/dev/null 2>"$tmp/stderr"; then
  record "long_run_with_output_every_loads" ok ""
else
  record "long_run_with_output_every_loads" fail "$(cat "$tmp/stderr")"
fi
# A run whose integration diverges (a fuzz finding: gravity gradient at
# n = 1000 rad/s, RK4 at h = 0.2 s) stops with exit 3 and says why; its
# files hold no NaN and no inf.
nonfinite='(^|[^a-z_])-?(nan|inf)([^a-z_]|$)'  # a value, not a key such as filter_infeasible_steps
"$bin" simulate "$src/scenarios/smallsat_sun.toml" --set disturbance.gravity_gradient.mean_motion=1000 \
  -o "$tmp/div" >/dev/null 2>"$tmp/stderr"
rc=$?
if [ "$rc" -ne 3 ]; then
  record "diverged_integration_stops" fail "exit code $rc, expected 3: $(head -c 300 "$tmp/stderr")"
elif ! grep -q "diverged to a non-finite state" "$tmp/stderr"; then
  record "diverged_integration_stops" fail "stderr does not say it diverged: $(head -c 300 "$tmp/stderr")"
elif grep -Eqi "$nonfinite" "$tmp/div/trajectory.csv" "$tmp/div/summary.json"; then
  record "diverged_integration_stops" fail "a NaN or an inf was written: $(grep -Eoi "$nonfinite" "$tmp/div"/* | head -3)"
else
  record "diverged_integration_stops" ok ""
fi
# A run that writes its files leaves no temporaries and no probe behind.
if "$bin" simulate "$E1" --set simulation.duration=1 -o "$tmp/new/run" >/dev/null 2>&1 &&
  [ "$(ls -A "$tmp/new/run" | sort | tr '\n' ' ')" = "summary.json trajectory.csv " ]; then
  record "written_run_has_exactly_its_files" ok ""
else
  record "written_run_has_exactly_its_files" fail "$(ls -A "$tmp/new/run" 2>&1 | tr '\n' ' ')"
fi

finish
