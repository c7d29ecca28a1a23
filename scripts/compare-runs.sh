#!/usr/bin/env bash
# Whether two keepout binaries give the same runs, byte for byte.
#
#   scripts/compare-runs.sh BASE_BINARY NEW_BINARY [SCENARIO_DIR]
#
# Runs `keepout simulate` with each binary on every scenarios/*.toml and on
# variants that reach the simulator's other paths (the safety filter in
# double and float, with the box and with wheels; wheels at their speed
# limit; the MEKF with delay and quantum; the tracking law; geometric-pd;
# substeps and sparse output; a diverged integration), then compares the exit codes,
# trajectory.csv byte for byte, and summary.json with its one
# non-deterministic line (wall_time_s) removed. Prints one line per run and
# exits 1 if any differs. A refactor of the simulator must pass it.
set -euo pipefail

if [[ $# -lt 2 ]]; then
  echo "usage: scripts/compare-runs.sh BASE_BINARY NEW_BINARY [SCENARIO_DIR]" >&2
  exit 2
fi
base=$1
new=$2
dir=${3:-$(dirname "$0")/../scenarios}
for b in "$base" "$new"; do
  if [[ ! -x $b ]]; then
    echo "scripts/compare-runs.sh: BINARY '$b' is not an executable file" >&2
    exit 2
  fi
done

# name|scenario|--set overrides (space-separated key=value, no spaces inside a value)
cases=()
for f in "$dir"/*.toml; do cases+=("$(basename "$f" .toml)|$(basename "$f")|"); done
cases+=(
  "example2_box_cbf|example2.toml|actuator.max_torque=[1,1,1] safety.filter=\"cbf\""
  "example2_box_cbf_float|example2.toml|actuator.max_torque=[1,1,1] safety.filter=\"cbf\" controller.scalar=\"float\""
  "example2_pd|example2.toml|controller.law=\"geometric-pd\""
  "wheels_cbf|example1_wheels.toml|safety.filter=\"cbf\""
  "wheels_cbf_float|example1_wheels.toml|safety.filter=\"cbf\" controller.scalar=\"float\""
  "smallsat_cbf|smallsat_sun.toml|safety.filter=\"cbf\""
  "smallsat_speed_limit|smallsat_sun.toml|actuator.wheels.initial_speed_rpm=5990"
  "smallsat_diverged|smallsat_sun.toml|disturbance.gravity_gradient.mean_motion=1000"
  "tracking_spin_ftsmc|tracking_spin.toml|controller.law=\"ftsmc-tracking\""
  "multi_sensor_box_cbf|multi_sensor.toml|actuator.max_torque=[1,1,1] safety.filter=\"cbf\""
  "example2_mekf_cbf_delay_quantum|example2.toml|actuator.max_torque=[1,1,1] safety.filter=\"cbf\" estimator.type=\"mekf\" timing.delay_steps=2 timing.torque_quantum_Nm=0.001"
  "wheels_mekf_cbf_delay_quantum|example1_wheels.toml|safety.filter=\"cbf\" estimator.type=\"mekf\" timing.delay_steps=1 timing.torque_quantum_Nm=0.0001"
  "kl_adaptive_mekf_blind|kulumani_lee_multi_adaptive.toml|estimator.type=\"mekf\" simulation.substeps=2 sensors.gyro.rate_hz=20000 sensors.star_tracker.sun_exclusion_deg=179 sensors.star_tracker.sun_direction=[1,0,0]"
  "smallsat_substeps_every7|smallsat_sun.toml|simulation.substeps=4 simulation.output_every=7"
  "example1_sinusoid_substeps|example1.toml|disturbance.model=\"sinusoid\" disturbance.amplitude=[0.1,0.2,0.3] disturbance.frequency=[0.1,0.05,0.2] simulation.substeps=3"
)

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
for c in "${cases[@]}"; do
  IFS='|' read -r name file sets <<<"$c"
  args=()
  for s in $sets; do args+=(--set "$s"); done
  rc=()
  for side in base new; do
    bin=$base
    [[ $side == new ]] && bin=$new
    set +e
    "$bin" simulate "$dir/$file" "${args[@]}" -o "$work/$side/$name" >"$work/$side.$name.out" 2>&1
    rc+=($?)
    set -e
  done
  why=""
  if [[ ${rc[0]} != "${rc[1]}" ]]; then
    why="exit codes ${rc[0]} and ${rc[1]}"
  elif [[ -f $work/base/$name/trajectory.csv ]]; then
    if ! cmp -s "$work/base/$name/trajectory.csv" "$work/new/$name/trajectory.csv"; then
      why="trajectory.csv differs"
    elif ! cmp -s <(grep -v '"wall_time_s"' "$work/base/$name/summary.json") \
                  <(grep -v '"wall_time_s"' "$work/new/$name/summary.json"); then
      why="summary.json differs"
    fi
  elif [[ -f $work/new/$name/trajectory.csv ]]; then
    why="only the new binary wrote outputs"
  fi
  if [[ -n $why ]]; then
    echo "DIFF  $name: $why"
    fail=1
  else
    echo "same  $name (exit ${rc[0]})"
  fi
done
exit $fail
