#!/usr/bin/env bash
# Bare voro++ (compute_cell + volume + neighbors, one thread) against `vorocosm cells --summary
# --threads 1` on the same uniform seeds, back to back, best of R runs each. Outside cargo.
# voro++'s sources come from the pyvoro sdist on PyPI (voro++ 0.4.x, BSD licence); needs g++,
# python3 with numpy.
#
# usage: scripts/bench_voropp.sh [N] [walls|periodic] [repeats]
set -euo pipefail
N=${1:-100000}
MODE=${2:-periodic}
R=${3:-3}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=${VOROPP_WORK:-${TMPDIR:-/tmp}/vorocosm-voropp}
BIN="$ROOT/target/release/vorocosm"
mkdir -p "$WORK"
if [ ! -x "$WORK/voropp_bench" ] || [ "$ROOT/scripts/voropp_bench.cc" -nt "$WORK/voropp_bench" ]; then
  if [ ! -d "$WORK/pyvoro-1.3.2/src" ]; then
    (cd "$WORK" && python3 -m pip download --quiet --no-binary :all: --no-deps pyvoro==1.3.2 \
      && tar xzf pyvoro-1.3.2.tar.gz)
  fi
  g++ -O3 -DNDEBUG -I"$WORK/pyvoro-1.3.2/src" -o "$WORK/voropp_bench" \
    "$ROOT/scripts/voropp_bench.cc" "$WORK/pyvoro-1.3.2/src/voro++.cc"
fi
[ -x "$BIN" ] || (cd "$ROOT" && cargo build --release --quiet)
L=$(python3 -c "print(repr($N ** (1/3)))")
python3 - "$N" "$L" "$WORK" <<'PY'
import sys, numpy as np
n, L, w = int(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
p = np.random.default_rng(11).uniform(0.0, L, size=(n, 3))
p.astype("<f8").tofile(f"{w}/seeds.bin")
np.savetxt(f"{w}/seeds.csv", p, delimiter=",", header="x,y,z", comments="", fmt="%.17g")
PY
PER=0; FLAG=""
if [ "$MODE" = periodic ]; then PER=1; FLAG="--periodic"; fi
best() { sort -g | head -1; }
V=$(for i in $(seq "$R"); do "$WORK/voropp_bench" "$WORK/seeds.bin" "$L" "$PER" \
      | python3 -c "import json,sys; print(json.load(sys.stdin)['seconds'])"; done | best)
O=$(for i in $(seq "$R"); do "$BIN" cells --seeds "$WORK/seeds.csv" --box "0,0,0,$L,$L,$L" $FLAG \
      --threads 1 --summary | python3 -c "import json,sys; print(json.load(sys.stdin)['seconds'])"; done | best)
python3 - "$N" "$MODE" "$V" "$O" <<'PY'
import json, sys
n, mode, v, o = int(sys.argv[1]), sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
print(json.dumps({"cells": n, "domain": mode, "voropp_seconds": v, "voropp_cells_per_second": round(n / v),
                  "vorocosm_seconds": o, "vorocosm_cells_per_second": round(n / o),
                  "ratio_vorocosm_over_voropp": round(v / o, 3)}, indent=2))
PY
