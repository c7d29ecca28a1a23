#!/usr/bin/env bash
# Makes the Python package of a build importable from any directory: writes
# keepout-build.pth (one line, the package's parent directory) into the
# interpreter's site-packages, or its user site when that is not writable.
# Args: PYTHON PACKAGE_PARENT_DIR. Idempotent.
set -euo pipefail
py=$1 dir=$2
[ -d "$dir/keepout" ] || { echo "keepout: $dir/keepout not built (KEEPOUT_BUILD_PYTHON=OFF?); skipping the .pth" >&2; exit 0; }
site=$("$py" -c 'import site; print(site.getsitepackages()[0])')
if ! { mkdir -p "$site" && [ -w "$site" ]; } 2>/dev/null; then
  site=$("$py" -c 'import site; print(site.getusersitepackages())')
  mkdir -p "$site"
fi
pth="$site/keepout-build.pth"
if [ "$(cat "$pth" 2>/dev/null)" != "$dir" ]; then
  echo "$dir" > "$pth"
  echo "keepout: $pth -> $dir" >&2
fi
