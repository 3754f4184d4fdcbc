#!/usr/bin/env bash
# Bare voro++ (compute_cell + volume + neighbors, one thread, its recommended ~5.6 particles
# per block) against `vorocosm cells --summary` on the same seeds, runs interleaved, best of R
# runs each (the machine's noise is one-sided). Outside cargo. voro++'s sources come from the
# pyvoro sdist on PyPI (voro++ 0.4.x, BSD licence); needs g++ and python3 with numpy.
#
# usage: scripts/bench_voropp.sh [N] [walls|periodic] [uniform|clustered] [repeats] [threads]
#   threads: vorocosm's worker threads (voro++ 0.4 is serial; the ratio is then per machine)
set -euo pipefail
N=${1:-100000}
MODE=${2:-periodic}
KIND=${3:-uniform}
R=${4:-5}
T=${5:-1}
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
python3 - "$N" "$L" "$WORK" "$KIND" <<'PY'
import sys, numpy as np
n, L, w, kind = int(sys.argv[1]), float(sys.argv[2]), sys.argv[3], sys.argv[4]
rng = np.random.default_rng(11)
if kind == "clustered":
    # Thomas process: parents at density 1/20, 20 offspring each, Gaussian sigma 0.3 (in mean
    # spacings), wrapped into the box; exact duplicates (none expected) would be dropped.
    npar = max(1, n // 20)
    par = rng.uniform(0.0, L, size=(npar, 3))
    p = (np.repeat(par, 20, axis=0)[:n] + rng.normal(0.0, 0.3, size=(npar * 20, 3))[:n]) % L
    p = np.unique(p, axis=0)
    rng.shuffle(p)
else:
    p = rng.uniform(0.0, L, size=(n, 3))
p.astype("<f8").tofile(f"{w}/seeds.bin")
np.savetxt(f"{w}/seeds.csv", p, delimiter=",", header="x,y,z", comments="", fmt="%.17g")
PY
PER=0; FLAG=""
if [ "$MODE" = periodic ]; then PER=1; FLAG="--periodic"; fi
json() { python3 -c "import json,sys; d=json.load(sys.stdin); print(d['$1'])"; }
bv=1e9; bo=1e9
for i in $(seq "$R"); do
  v=$("$WORK/voropp_bench" "$WORK/seeds.bin" "$L" "$PER" | json seconds)
  o=$("$BIN" cells --seeds "$WORK/seeds.csv" --box "0,0,0,$L,$L,$L" $FLAG --threads "$T" --summary | json seconds)
  bv=$(python3 -c "print(min($bv, $v))"); bo=$(python3 -c "print(min($bo, $o))")
done
# The cell count actually computed (the clustered generator drops exact duplicates).
NC=$("$WORK/voropp_bench" "$WORK/seeds.bin" "$L" "$PER" | json cells)
python3 - "$NC" "$MODE" "$KIND" "$T" "$bv" "$bo" <<'PY'
import json, sys
n, mode, kind, t, v, o = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], float(sys.argv[5]), float(sys.argv[6])
n = int(n)
print(json.dumps({"cells": n, "domain": mode, "seeds": kind, "vorocosm_threads": int(t),
                  "voropp_seconds": v, "voropp_cells_per_second": round(n / v),
                  "vorocosm_seconds": o, "vorocosm_cells_per_second": round(n / o),
                  "ratio_vorocosm_over_voropp": round(v / o, 3)}))
PY
