#!/usr/bin/env bash
# Builds Corrfunc from PyPI in a scratch venv (needs GSL) and compares its pair counts and
# throughput with vorocosm's on the same points and bins (see scripts/corrfunc_compare.py).
# Usage: scripts/corrfunc_compare.sh [SCRATCH_DIR] [extra args of corrfunc_compare.py]
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
scratch="${1:-/tmp/vorocosm-corrfunc}"; shift || true
mkdir -p "$scratch"
if ! dpkg -s libgsl-dev >/dev/null 2>&1; then
  apt-get update -qq && apt-get install -y -qq libgsl-dev
fi
if [ ! -x "$scratch/venv/bin/python" ]; then
  python3 -m venv "$scratch/venv"
fi
"$scratch/venv/bin/python" -c "import Corrfunc" 2>/dev/null || \
  "$scratch/venv/bin/pip" install -q numpy corrfunc
(cd "$here" && cargo build --release --quiet)
exec "$scratch/venv/bin/python" "$here/scripts/corrfunc_compare.py" "$here/target/release/vorocosm" "$scratch/work" "$@"
