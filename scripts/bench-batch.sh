#!/usr/bin/env bash
# Batch planning against one process per route (issue 18, docs/BENCHMARKS.md "Batch
# planning"): 60 mixed routes of 8–25 m (15 lines, circles, sines and polylines) on one
# graph, planned (1) by one `mps plan --route` process each, one after another, (2) by one
# `mps plan --routes` batch and (3) by three concurrent `--shard K/3` processes into one
# folder. Prints the wall time per route of (1) and (2), their ratio, and checks that all
# three wrote the same bytes for every route.
#
#   scripts/bench-batch.sh GRAPH.mpsgraph [WORKDIR]
#
# GRAPH: e.g. the tiled 20-copy library's graph (`make bench-tiled`, then
# `mps graph bench/cache/tiled-20/lib.mpslib -o t20.mpsgraph`). WORKDIR (default a new
# temporary folder) receives routes.txt, separate/, batch/ and shards/.
set -euo pipefail
MPS=${MPS:-target/release/mps}
graph=${1:?usage: scripts/bench-batch.sh GRAPH.mpsgraph [WORKDIR]}
work=${2:-$(mktemp -d)}
mkdir -p "$work"
rm -rf "$work/separate" "$work/batch" "$work/shards"
mkdir -p "$work/separate"

# The routes: lengths 8–25 m in equal steps within each kind.
awk 'BEGIN {
  for (i = 0; i < 15; i++) {
    L = 8 + 17 * i / 14
    printf "line-%02d line:length=%.2f\n", i, L
    r = L / (2 * 3.14159265)
    printf "circle-%02d circle:radius=%.3f,direction=%s\n", i, r, (i % 2 ? "cw" : "ccw")
    printf "sine-%02d sine:amplitude=%.2f,wavelength=%.2f,length=%.2f\n", i, 0.4 + 0.05 * i, 6 + (i % 5), L
    # Three legs turning about 30° one way, then the other (legs of L/3 each).
    a = L / 3; d = a * 0.5; e = a * 0.866
    printf "poly-%02d polyline:0,0;0,%.2f;%.2f,%.2f;%.2f,%.2f\n", i, a, (i % 2 ? d : -d), a + e, (i % 2 ? d : -d), a + e + a
  }
}' > "$work/routes.txt"
n=$(grep -c . "$work/routes.txt")

now() { date +%s.%N; }
echo "graph: $graph; $n routes; $(nproc) cores; work in $work"
echo "load average at the start: $(cut -d' ' -f1-3 /proc/loadavg)"

t0=$(now)
while read -r name route; do
  "$MPS" -q plan "$graph" --route "$route" -o "$work/separate/$name.mpsplan" || echo "separate: $name found no plan"
done < "$work/routes.txt"
t1=$(now)
"$MPS" plan "$graph" --routes "$work/routes.txt" -o "$work/batch" || true
t2=$(now)
pids=()
for k in 0 1 2; do
  "$MPS" -q plan "$graph" --routes "$work/routes.txt" -o "$work/shards" --shard "$k/3" & pids+=($!)
done
for p in "${pids[@]}"; do wait "$p" || true; done
t3=$(now)
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"

same=0; differ=0
while read -r name route; do
  if cmp -s "$work/separate/$name.mpsplan" "$work/batch/$name.mpsplan" \
     && cmp -s "$work/batch/$name.mpsplan" "$work/shards/$name.mpsplan"; then
    same=$((same + 1))
  else
    differ=$((differ + 1)); echo "DIFFERENT: $name"
  fi
done < "$work/routes.txt"

awk -v n="$n" -v a="$t0" -v b="$t1" -v c="$t2" -v d="$t3" -v same="$same" -v differ="$differ" 'BEGIN {
  sep = (b - a) / n; bat = (c - b) / n
  printf "separate processes: %.1f s in all, %.3f s per route\n", b - a, sep
  printf "one batch:          %.1f s in all, %.3f s per route\n", c - b, bat
  printf "three shards:       %.1f s in all (concurrent)\n", d - c
  printf "batch / separate per route: %.2f\n", bat / sep
  printf "identical plans (separate = batch = shards): %d of %d, different: %d\n", same, n, differ
  exit (differ > 0 || bat / sep > 0.6)
}'
