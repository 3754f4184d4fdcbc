#!/usr/bin/env bash
# A/B timing of two builds of `examples/throughput.rs` (e.g. before and after a change), one
# thread, runs interleaved, best rate of R each (this VM's timing noise is one-sided).
#
# usage: scripts/ab_throughput.sh BIN_A BIN_B [N] [periodic|walls] [R]
#   build each with `cargo build --release --example throughput` and copy
#   target/release/examples/throughput aside.
set -euo pipefail
A=$1; B=$2; N=${3:-100000}; M=${4:-periodic}; R=${5:-8}
rate() { RAYON_NUM_THREADS=1 "$1" "$N" "$M" | grep -o 'rate=[0-9]*' | cut -d= -f2; }
ba=0; bb=0
for _ in $(seq "$R"); do
  a=$(rate "$A"); b=$(rate "$B")
  [ "$a" -gt "$ba" ] && ba=$a
  [ "$b" -gt "$bb" ] && bb=$b
done
python3 -c "print({'best_a': $ba, 'best_b': $bb, 'b_over_a': round($bb / $ba, 3)})"
