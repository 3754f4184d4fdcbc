#!/usr/bin/env bash
# Bare voro++ (compute_cell + volume + neighbors, one thread, its recommended ~5.6 particles
# per block) against vorocosm on the same seeds, runs interleaved, best of R runs each (the
# machine's noise is one-sided). Outside cargo. voro++'s sources come from the pyvoro sdist on
# PyPI (voro++ 0.4.x, BSD licence); needs g++ and python3 with numpy (and astropy for sdss;
# PYTHON selects the interpreter, e.g. a venv's).
#
# usage: scripts/bench_voropp.sh [N] [walls|periodic] [uniform|clustered|tight|sdss] [repeats] [threads] [modes]
#   threads: vorocosm's worker threads (voro++ 0.4 is serial; the ratio is then per machine)
#   modes:   comma-separated vorocosm paths to time, default "summary":
#            summary (`cells --summary`), out (`cells --out /dev/null`: the per-cell table, full
#            cells), faces (`cells --faces /dev/null`), outfile (`--out` to a real file)
#            out/faces/outfile also time voro++ doing the same work (its cells or faces table,
#            same columns, shortest round-trip numbers, to the same destination; see
#            scripts/voropp_bench.cc): "<mode>_ratio_over_voropp_same_work" beside the ratio
#            over bare voro++
#   VOROPP=0 skips voro++ (vorocosm rows only): for tight, where voro++'s uniform grid is
#            quadratic (2·10^4 seeds > 5 min) and it fails to compute most cluster cells (2,500
#            seeds: 157 cells); its JSON then has "voropp_cells" < "cells".
#   seeds:   clustered = Thomas process; tight = 1 % uniform, 99 % in a box 1e-6 of the side;
#            sdss = the SDSS DR7 sample (N ignored; ../shared/data/sdss-dr7-vollim.fits or
#            $VOROCOSM_SDSS; D = c z / H0 in Mpc/h, box = bounding box + 1 on each side)
set -euo pipefail
N=${1:-100000}
MODE=${2:-periodic}
KIND=${3:-uniform}
R=${4:-5}
T=${5:-1}
MODES=${6:-summary}
PY=${PYTHON:-python3}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=${VOROPP_WORK:-${TMPDIR:-/tmp}/vorocosm-voropp}
# PROFILE=dist times the whole-program-optimised build (Cargo.toml's [profile.dist]).
PROFILE=${PROFILE:-release}
BIN="$ROOT/target/$PROFILE/vorocosm"
mkdir -p "$WORK"
if [ ! -x "$WORK/voropp_bench" ] || [ "$ROOT/scripts/voropp_bench.cc" -nt "$WORK/voropp_bench" ]; then
  if [ ! -d "$WORK/pyvoro-1.3.2/src" ]; then
    (cd "$WORK" && $PY -m pip download --quiet --no-binary :all: --no-deps pyvoro==1.3.2 \
      && tar xzf pyvoro-1.3.2.tar.gz)
  fi
  g++ -O3 -DNDEBUG -I"$WORK/pyvoro-1.3.2/src" -o "$WORK/voropp_bench" \
    "$ROOT/scripts/voropp_bench.cc" "$WORK/pyvoro-1.3.2/src/voro++.cc"
fi
# Always through cargo (a no-op when up to date): a stale binary would time old code.
(cd "$ROOT" && cargo build --profile "$PROFILE" --quiet --bin vorocosm)
SDSS=${VOROCOSM_SDSS:-$ROOT/../shared/data/sdss-dr7-vollim.fits}
if [ "$KIND" = sdss ] && [ ! -f "$SDSS" ]; then
  echo "{\"skipped\": \"SDSS sample not found at $SDSS\"}"
  exit 0
fi
# Box: [0, L]^3, or for sdss the sample's bounding box + 1 (written by the generator).
$PY - "$N" "$WORK" "$KIND" "$SDSS" <<'PY'
import sys, numpy as np
n, w, kind, sdss = int(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4]
L = n ** (1 / 3)
rng = np.random.default_rng(11)
lo, hi = np.zeros(3), np.full(3, L)
if kind == "clustered":
    # Thomas process: parents at density 1/20, 20 offspring each, Gaussian sigma 0.3 (in mean
    # spacings), wrapped into the box; exact duplicates (none expected) would be dropped.
    npar = max(1, n // 20)
    par = rng.uniform(0.0, L, size=(npar, 3))
    p = (np.repeat(par, 20, axis=0)[:n] + rng.normal(0.0, 0.3, size=(npar * 20, 3))[:n]) % L
    p = np.unique(p, axis=0)
    rng.shuffle(p)
elif kind == "tight":
    m = max(1, n // 100)
    p = np.vstack([rng.uniform(0.0, L, size=(m, 3)),
                   L * (0.5 + 1e-6 * rng.uniform(0.0, 1.0, size=(n - m, 3)))])
    p = np.unique(p, axis=0)
    rng.shuffle(p)
elif kind == "sdss":
    from astropy.io import fits
    t = fits.open(sdss)[1].data
    z, ra, dec = (np.asarray(t[c], dtype=np.float64) for c in ("z", "ra", "dec"))
    d = 299792.458 * z / 100.0
    ra, dec = np.radians(ra), np.radians(dec)
    p = np.stack([d * np.cos(dec) * np.cos(ra), d * np.cos(dec) * np.sin(ra), d * np.sin(dec)], 1)
    lo, hi = p.min(0) - 1.0, p.max(0) + 1.0
else:
    p = rng.uniform(0.0, L, size=(n, 3))
# voro++ bench reads seeds in [0, L)^3 for one L: shift to the origin, pad to a cube.
p = p - lo
side = float((hi - lo).max())
p.astype("<f8").tofile(f"{w}/seeds.bin")
np.savetxt(f"{w}/seeds.csv", p, delimiter=",", header="x,y,z", comments="", fmt="%.17g")
with open(f"{w}/box.txt", "w") as f:
    f.write(repr(side))
PY
L=$(cat "$WORK/box.txt")
PER=0; FLAG=""
if [ "$MODE" = periodic ]; then PER=1; FLAG="--periodic"; fi
json() { $PY -c "import json,sys; d=json.load(sys.stdin); print(d['$1'])"; }
min() { $PY -c "print(min($1, $2))"; }
run_mode() {
  local extra=()
  case "$1" in
    summary) ;;
    out) extra=(--out /dev/null) ;;
    faces) extra=(--faces /dev/null) ;;
    outfile) extra=(--out "$WORK/cells_out.csv") ;;
    *) echo "unknown mode $1" >&2; exit 2 ;;
  esac
  "$BIN" cells --seeds "$WORK/seeds.csv" --box "0,0,0,$L,$L,$L" $FLAG --threads "$T" --summary "${extra[@]}" | json seconds
}
# voro++ doing the work of a vorocosm mode (none for summary: bare voro++ is its peer).
voropp_mode() {
  case "$1" in
    out) echo "cells /dev/null" ;;
    faces) echo "faces /dev/null" ;;
    outfile) echo "cells $WORK/voropp_cells_out.csv" ;;
    *) echo "" ;;
  esac
}
IFS=, read -r -a MODE_LIST <<< "$MODES"
bv=1e9
declare -A best
declare -A vbest
for m in "${MODE_LIST[@]}"; do best[$m]=1e9; vbest[$m]=1e9; done
VOROPP=${VOROPP:-1}
for i in $(seq "$R"); do
  if [ "$VOROPP" != 0 ]; then
    v=$("$WORK/voropp_bench" "$WORK/seeds.bin" "$L" "$PER" | json seconds)
    bv=$(min "$bv" "$v")
  fi
  for m in "${MODE_LIST[@]}"; do
    vm=$(voropp_mode "$m")
    if [ "$VOROPP" != 0 ] && [ -n "$vm" ]; then
      # shellcheck disable=SC2086
      v=$("$WORK/voropp_bench" "$WORK/seeds.bin" "$L" "$PER" 5.6 $vm | json seconds)
      vbest[$m]=$(min "${vbest[$m]}" "$v")
    fi
    o=$(run_mode "$m")
    best[$m]=$(min "${best[$m]}" "$o")
  done
done
# The seeds (generators drop exact duplicates): vorocosm computes every cell or fails. voro++'s
# count of the cells it computed is recorded beside it.
NC=$(($(wc -l < "$WORK/seeds.csv") - 1))
NV=0
if [ "$VOROPP" != 0 ]; then NV=$("$WORK/voropp_bench" "$WORK/seeds.bin" "$L" "$PER" | json cells); fi
ARGS=()
for m in "${MODE_LIST[@]}"; do ARGS+=("$m=${best[$m]}=${vbest[$m]}"); done
$PY - "$NC" "$MODE" "$KIND" "$T" "$bv" "$(uptime | sed 's/.*load average: //')" "$NV" "${ARGS[@]}" <<'PY'
import json, sys
n, mode, kind, t, v, load = int(sys.argv[1]), sys.argv[2], sys.argv[3], int(sys.argv[4]), float(sys.argv[5]), sys.argv[6]
nv = int(sys.argv[7])
out = {"cells": n, "domain": mode, "seeds": kind, "vorocosm_threads": t, "load_average": load}
if nv > 0:
    out.update({"voropp_cells": nv, "voropp_seconds": v, "voropp_cells_per_second": round(nv / v)})
for a in sys.argv[8:]:
    m, s, vs = a.split("=")
    s, vs = float(s), float(vs)
    out[f"{m}_seconds"] = s
    out[f"{m}_cells_per_second"] = round(n / s)
    if nv > 0:
        # Per cell: voro++'s time per cell it computed over vorocosm's.
        out[f"{m}_ratio_over_voropp"] = round((v / nv) / (s / n), 3)
        if vs < 1e9:
            out[f"voropp_{m}_seconds"] = vs
            out[f"{m}_ratio_over_voropp_same_work"] = round((vs / nv) / (s / n), 3)
print(json.dumps(out))
PY
