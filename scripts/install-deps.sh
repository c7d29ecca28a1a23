#!/usr/bin/env bash
# Installs keepout's Debian build and test dependencies when they are missing.
# Idempotent: does nothing (and needs no network) when all are installed.
#   --tools  also the analysis tools of make sanitize, fuzz and lint: clang
#            with its sanitizer and libFuzzer runtimes, clang-tidy, cppcheck.
#   --flight also the cross toolchains of make flight (docs/c_api.md, "Flight
#            builds"): arm-none-eabi gcc with newlib's libstdc++ for the
#            Cortex-M7 image, aarch64-linux-gnu g++ and qemu-user to run the
#            C interface's test on aarch64.
set -euo pipefail

PACKAGES=(
  cmake g++ make
  libeigen3-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libbenchmark-dev liberfa-dev pkg-config
  python3-dev pybind11-dev python3-numpy python3-matplotlib python3-pytest python3-pil python3-distributed
  python3-pandas
)

for option in "$@"; do
  case "$option" in
    --tools) PACKAGES+=(clang libclang-rt-14-dev clang-tidy cppcheck) ;;
    --flight) PACKAGES+=(gcc-arm-none-eabi libstdc++-arm-none-eabi-newlib g++-aarch64-linux-gnu qemu-user) ;;
    *) echo "keepout: install-deps.sh: unknown option $option (--tools, --flight)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "keepout: installing missing Debian packages: ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "keepout: error: not root and no sudo; install as root: apt-get install ${missing[*]}" >&2
    exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
