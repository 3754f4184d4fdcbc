#!/usr/bin/env bash
# The full matrix of issue 11 in one command: voro++ and vorocosm (`--summary`, `--out`,
# `--faces`) on 10^5 and 10^6 uniform, clustered (Thomas) and tight-cluster seeds and the SDSS
# sample, walls and periodic, 1 and 2 vorocosm threads; one JSON line per row (each with the
# load average), best of R runs (default 3); tight rows without voro++ (see bench_voropp.sh).
# Run on an idle machine.
#
# usage: scripts/bench_matrix.sh [repeats] > matrix.jsonl
set -euo pipefail
R=${1:-3}
HERE=$(cd "$(dirname "$0")" && pwd)
for kind in uniform clustered tight sdss; do
  for n in 100000 1000000; do
    if [ "$kind" = sdss ] && [ "$n" != 100000 ]; then continue; fi
    if [ "$kind" = tight ] && [ "$n" != 100000 ]; then continue; fi
    for domain in walls periodic; do
      for t in 1 2; do
        # voro++ is quadratic on the tight cluster (and fails most of its cells): vorocosm only.
        VOROPP=$([ "$kind" = tight ] && echo 0 || echo 1) \
          "$HERE/bench_voropp.sh" "$n" "$domain" "$kind" "$R" "$t" summary,out,faces
      done
    done
  done
done
