#!/usr/bin/env bash
# Search at scale (issue 17, docs/BENCHMARKS.md "Search at scale"): the routes of the
# issue planned on one graph, one `mps plan --json` process per route and search under
# `/usr/bin/time`, printing process wall / peak RSS and what the plan reports (search time,
# expanded states, cost), with the load average before and after.
#
#   scripts/bench-search.sh GRAPH.mpsgraph [SEARCH...]     (default searches: bounded)
#
# TIMEOUT (seconds, default 60) ends a run; MPS names the binary (target/release/mps).
# The figure-eight and the 200 m wander are written by scripts/results.py's generators.
set -euo pipefail
MPS=${MPS:-target/release/mps}
TIMEOUT=${TIMEOUT:-60}
graph=${1:?usage: scripts/bench-search.sh GRAPH.mpsgraph [SEARCH...]}
shift
searches=("${@:-bounded}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 - "$work" <<'PY'
import json, sys, os
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath("scripts/results.py"))))
import results
json.dump(results.figure_eight(), open(os.path.join(sys.argv[1], "figure8.json"), "w"))
json.dump(results.wander(), open(os.path.join(sys.argv[1], "wander200.json"), "w"))
PY
routes=("line:length=40" "circle:radius=3" "sine:amplitude=1,wavelength=8,length=40"
        "polyline:0,0;2,3;0,6;2,9;0,12" "$work/figure8.json" "$work/wander200.json")
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for search in "${searches[@]}"; do
  for route in "${routes[@]}"; do
    if out=$(/usr/bin/time -f "%e %M" -o "$work/time" timeout "$TIMEOUT" "$MPS" plan "$graph" --route "$route" \
        --search "$search" -o "$work/p.mpsplan" --json 2>"$work/err"); then
      plan=$(printf '%s' "$out" | python3 -c 'import json,sys; d=json.load(sys.stdin); print("search %.3f s, %d states, cost %.3f" % (d["search_time_s"], d["expanded"], d["cost"]))')
    else
      plan="no plan within ${TIMEOUT} s ($(head -c 200 "$work/err"))"
    fi
    read -r wall rss < <(tail -1 "$work/time" | awk '{print $(NF-1), $NF}')
    echo "$search | $(basename "$route") | wall ${wall} s, ${rss} KB | $plan"
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
