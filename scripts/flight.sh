#!/usr/bin/env bash
# make flight: the control layer and the C interface on two flight
# processors, with Debian's cross toolchains (docs/c_api.md, "Flight builds").
#
#   flight.sh cortex-m7 OUT_DIR
#       The core and control sources in float for a Cortex-M7
#       (-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -Os -fno-exceptions
#       -fno-rtti), linked with newlib-nano and nosys into a bare-metal image
#       (flight/cortex-m7/) that calls every entry point of the C interface
#       in float. Checks the image for malloc, free, operator new and delete
#       and __cxa_throw (tests/capi/check_symbols.sh), and reports its
#       .text, .data and .bss and the stack depth of each entry point
#       (scripts/stack_depth.py, from -fstack-usage and -fcallgraph-info).
#   flight.sh aarch64 OUT_DIR REFERENCE_DIR
#       The C interface's test program (tests/capi/test_capi.c), in double
#       and in float, cross-compiled for aarch64 with the library and run
#       under qemu-aarch64 on the cases the x86 build wrote to REFERENCE_DIR
#       (keepout_capi_reference): the torques to 1e-12 relative in double,
#       1e-5 in float.
#   flight.sh all HOST_BUILD_DIR
#       make flight: writes the reference with the host build's
#       keepout_capi_reference, then both of the above, in HOST_BUILD_DIR/flight.
#
# A target whose toolchain is missing exits 77 (CTest's skip), saying which
# packages to install (scripts/install-deps.sh --flight).
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
jobs=${JOBS:-$(nproc)}
version=$(sed -n 's/^project(keepout VERSION \([0-9.]*\).*/\1/p' CMakeLists.txt)
ccache=$(command -v ccache || true)
warnings="-Wall -Wextra -Wpedantic -Wshadow -Werror"
# The sources of the core and control layers: every file of their folders
# (CMakeLists.txt lists the same ones).
sources=("$src"/src/core/*.cpp "$src"/src/control/*.cpp "$src"/src/estimation/*.cpp)

need() {  # need TARGET PACKAGES TOOL...: exit 77 unless every tool is on PATH
  local target=$1 packages=$2
  shift 2
  for tool in "$@"; do
    if ! command -v "$tool" > /dev/null; then
      echo "flight $target: skipped: $tool is not installed (Debian: $packages; scripts/install-deps.sh --flight)"
      exit 77
    fi
  done
}

# compile LAUNCHER CXX FLAGS... -- OUT_DIR: each source to OUT_DIR/<name>.o,
# $jobs at a time, through LAUNCHER (ccache, or "" for none).
compile() {
  local launcher=$1 cxx=$2
  shift 2
  local flags=()
  while [ "$1" != -- ]; do flags+=("$1"); shift; done
  local out=$2
  mkdir -p "$out"
  printf '%s\n' "${sources[@]}" | xargs -P "$jobs" -I{} sh -c \
    'f="$1"; shift; o="$1"; shift; exec "$@" -c "$f" -o "$o/$(basename "$f").o"' _ {} "$out" \
    $launcher "$cxx" "${flags[@]}"
}

cortex_m7() {
  local out=$1/cortex-m7
  need cortex-m7 "gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib" arm-none-eabi-g++ arm-none-eabi-gcc \
    arm-none-eabi-nm arm-none-eabi-size arm-none-eabi-objdump
  local arch=(-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb)
  if ! echo '#include <memory>' | arm-none-eabi-g++ "${arch[@]}" -x c++ -fsyntax-only - 2> /dev/null; then
    echo "flight cortex-m7: skipped: no C++ library for arm-none-eabi (Debian: libstdc++-arm-none-eabi-newlib)"
    exit 77
  fi
  rm -rf "$out" && mkdir -p "$out/obj"
  # -fstack-usage and -fcallgraph-info=su leave each object's frames and calls
  # beside it (.su, .ci) for the depth of the chains; not through ccache, which
  # does not keep the .ci files. Eigen: fixed-size only, no heap
  # (EIGEN_NO_MALLOC), no SIMD (the M7 has none), no iostream.
  local common=("${arch[@]}" -Os -ffunction-sections -fdata-sections -fstack-usage -fcallgraph-info=su -DNDEBUG)
  compile "" arm-none-eabi-g++ "${common[@]}" -std=c++20 -fno-exceptions -fno-rtti $warnings -Wno-psabi \
    -DEIGEN_NO_MALLOC -DEIGEN_DONT_VECTORIZE -DEIGEN_NO_IO -DKEEPOUT_VERSION="\"$version\"" \
    -I"$src/include" -I/usr/include/eigen3 -- "$out/obj"
  arm-none-eabi-gcc "${common[@]}" -std=c99 $warnings -DKEEPOUT_REAL_FLOAT -I"$src/include" \
    -c flight/cortex-m7/main.c -o "$out/obj/main.c.o"
  arm-none-eabi-gcc "${common[@]}" -std=c99 $warnings -c flight/cortex-m7/startup.c -o "$out/obj/startup.c.o"
  arm-none-eabi-ar rcs "$out/libkeepout_control.a" "$out"/obj/*.cpp.o
  arm-none-eabi-g++ "${arch[@]}" -Os -nostartfiles --specs=nano.specs --specs=nosys.specs -T flight/cortex-m7/link.ld \
    -Wl,--gc-sections -Wl,-Map="$out/image.map" "$out/obj/startup.c.o" "$out/obj/main.c.o" \
    "$out/libkeepout_control.a" -lm -o "$out/image.elf"

  echo "== flight cortex-m7: $out/image.elf"
  bash tests/capi/check_symbols.sh arm-none-eabi-nm "$out/image.elf"
  arm-none-eabi-size -A "$out/image.elf" | awk '
    $1 == ".isr_vector" || $1 == ".text" || $1 == ".ARM.exidx" || $1 == ".init_array" { text += $2 }
    $1 == ".data" { data = $2 } $1 == ".bss" { bss = $2 }
    END { printf "sizes [bytes]: .text %d (with the vector table and the unwind index), .data %d, .bss %d\n", text, data, bss }'
  /usr/bin/python3 scripts/image_sizes.py "$out/image.map"
  # The entry points' stack depths; the update's per law, through each law's update.
  local update=keepout_law_update_f32
  /usr/bin/python3 scripts/stack_depth.py arm-none-eabi-objdump "$out/image.elf" "$out/obj" \
    "$update/_ZN7keepout8FtsmcLawIfE6updateERKNS_14AttitudeStateTIfEERKNS_18AttitudeReferenceTIfEEf" \
    "$update/_ZNK7keepout14KulumaniLeeLawIfE6updateERKNS_14AttitudeStateTIfEERKNS_18AttitudeReferenceTIfEEf" \
    "$update/_ZNK7keepout14GeometricPdLawIfE6updateERKNS_14AttitudeStateTIfEERKNS_18AttitudeReferenceTIfEEf" \
    keepout_safety_filter_apply_f32 keepout_law_set_cones_f32 keepout_law_internal_state_rate_f32 \
    keepout_ftsmc_smallest_lambda_f32 \
    keepout_law_init_ftsmc_f32 keepout_law_init_kulumani_lee_f32 keepout_law_init_geometric_pd_f32 \
    keepout_safety_filter_init_f32 keepout_kulumani_lee_config_default_f32 | tee "$out/stack.txt"
}

aarch64() {
  local out=$1/aarch64 reference=$2
  need aarch64 "g++-aarch64-linux-gnu qemu-user" aarch64-linux-gnu-g++ aarch64-linux-gnu-gcc aarch64-linux-gnu-ar \
    qemu-aarch64
  [ -f "$reference/index.txt" ] || { echo "flight aarch64: no reference in $reference (keepout_capi_reference)" >&2; exit 1; }
  rm -rf "$out" && mkdir -p "$out/obj"
  # As the host's Release build (-O3 -DNDEBUG), with the arithmetic in the
  # x86 build's order: no a * b + c contracted into one fused operation
  # (-ffp-contract=off; the x86 build has no FMA), and no Eigen SIMD
  # (EIGEN_DONT_VECTORIZE): with Eigen's NEON code the float torques part
  # from the x86 (SSE) ones in their last bits, to 1.1e-5 relative; without
  # it they are x86's bit for bit (docs/c_api.md). The difference left is
  # the two C libraries' (glibc's asinf and acosf, in the filter).
  local common=(-O3 -DNDEBUG -ffp-contract=off)
  compile "$ccache" aarch64-linux-gnu-g++ "${common[@]}" -std=c++20 -fno-exceptions -fno-rtti $warnings -Wno-psabi \
    -DEIGEN_DONT_VECTORIZE -DKEEPOUT_VERSION="\"$version\"" -I"$src/include" -I/usr/include/eigen3 -- "$out/obj"
  aarch64-linux-gnu-ar rcs "$out/libkeepout_control.a" "$out"/obj/*.cpp.o
  local rc=0
  for scalar in double float; do
    local define=()
    [ "$scalar" = float ] && define=(-DKEEPOUT_REAL_FLOAT)
    aarch64-linux-gnu-gcc "${common[@]}" -std=c99 $warnings "${define[@]}" -DKEEPOUT_EXPECTED_VERSION="\"$version\"" \
      -I"$src/include" -c tests/capi/test_capi.c -o "$out/test_capi_$scalar.o"
    aarch64-linux-gnu-g++ "$out/test_capi_$scalar.o" "$out/libkeepout_control.a" -lm -o "$out/keepout_capi_test_$scalar"
    echo "== flight aarch64: keepout_capi_test_$scalar under qemu-aarch64"
    qemu-aarch64 -L /usr/aarch64-linux-gnu "$out/keepout_capi_test_$scalar" "$reference" > "$out/$scalar.log" 2>&1 || rc=1
    grep -E '^FAILED|torque within|filtered|lambda' "$out/$scalar.log" || true
    grep -c '^ok' "$out/$scalar.log" | sed "s/^/checks passed: /"
  done
  return $rc
}

case "${1:-}" in
  cortex-m7) cortex_m7 "$2" ;;
  aarch64) aarch64 "$2" "$3" ;;
  all)
    build=$2
    reference="$build/flight/reference"
    "$build/tests/keepout_capi_reference" "$src" "$reference"
    skipped=0
    for target in cortex-m7 aarch64; do
      rc=0
      bash "$0" "$target" "$build/flight" "$reference" || rc=$?
      [ $rc -eq 77 ] && skipped=1 && continue
      [ $rc -eq 0 ] || exit $rc
    done
    [ $skipped -eq 0 ] || { echo "flight: a toolchain is missing (scripts/install-deps.sh --flight)" >&2; exit 1; }
    ;;
  *) echo "usage: flight.sh cortex-m7 OUT_DIR | aarch64 OUT_DIR REFERENCE_DIR | all HOST_BUILD_DIR" >&2; exit 2 ;;
esac
