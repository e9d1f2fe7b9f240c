#!/usr/bin/env bash
# Shows that a refactor changed no output: builds two revisions of mps and runs the whole
# pipeline (extract, graph, plan, assemble to BVH, GLB, SVG and HTML, eval) with each on
# the fixture library and, when ../shared/mocap is there, the paper-analogue library, on
# the circle and the sine; then compares every file byte for byte.
#
#   scripts/same-outputs.sh [BASE [HEAD]]
#
# BASE defaults to HEAD (the last commit), HEAD to the working tree as it is. A revision
# other than the working tree is checked out into a temporary worktree and built there
# (set SAME_OUTPUTS_TARGET to a cargo target folder to reuse between runs). Exits 0 when
# every file is identical, 1 with the differing files listed otherwise.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
base=${1:-HEAD}
head=${2:-WORKTREE}
work=$(mktemp -d "${TMPDIR:-/tmp}/mps-same.XXXXXX")
trees=()
cleanup() {
  for t in "${trees[@]}"; do git -C "$root" worktree remove --force "$t" >/dev/null 2>&1 || true; done
  rm -rf "$work"
}
trap cleanup EXIT
mocap=${MPS_MOCAP_DIR:-$root/../shared/mocap}
# The build id enters artifact fingerprints; both builds get the same one, so only what
# the code computes can differ.
export MPS_BUILD_ID=same-outputs

# Builds revision $1 and prints the path of its mps binary.
build() {
  local rev=$1 dir target
  if [ "$rev" = WORKTREE ]; then
    dir=$root
    target=${CARGO_TARGET_DIR:-$root/target}
  else
    dir=$work/tree-$(git -C "$root" rev-parse --short "$rev")
    git -C "$root" worktree add --detach -q "$dir" "$rev"
    trees+=("$dir")
    target=${SAME_OUTPUTS_TARGET:-$work/target}
  fi
  (cd "$dir" && CARGO_TARGET_DIR=$target cargo build -q --release -p mps-cli >&2)
  echo "$target/release/mps"
}

# Runs the pipeline with binary $1 into folder $2.
pipeline() {
  local mps=$1 out=$2 lib
  mkdir -p "$out"
  run_lib() {
    local name=$1; shift
    "$mps" extract "$@" -o "$out/$name.mpslib" -q
    "$mps" graph "$out/$name.mpslib" -o "$out/$name.mpsgraph" -q
    for r in circle:radius=3 sine:amplitude=1,wavelength=8,length=40; do
      local tag=$name-${r%%:*}
      "$mps" plan "$out/$name.mpsgraph" --route "$r" -o "$out/$tag.mpsplan" -q
      "$mps" assemble "$out/$tag.mpsplan" --graph "$out/$name.mpsgraph" -q \
        -o "$out/$tag.bvh" -o "$out/$tag.glb" -o "$out/$tag.svg" -o "$out/$tag.html"
      "$mps" eval "$out/$tag.bvh" --route "$r" --json >"$out/$tag.eval.json"
      "$mps" inspect "$out/$tag.mpsplan" --json >"$out/$tag.inspect.json"
    done
    "$mps" inspect "$out/$name.mpsgraph" --json >"$out/$name.graph.json"
  }
  run_lib fixture "$root"/fixtures/walks/*.bvh
  if [ -d "$mocap/bandai_namco_1" ]; then
    run_lib paper "$mocap/bandai_namco_1/dataset-1_walk_normal_001.bvh" "$mocap/bandai_namco_1/dataset-1_walk_feminine_001.bvh"
  else
    echo "note: no $mocap: the paper-analogue library is left out" >&2
  fi
}

a=$(build "$base")
pipeline "$a" "$work/a"
b=$(build "$head")
pipeline "$b" "$work/b"
(cd "$work/a" && sha256sum -- *) >"$work/a.sums"
(cd "$work/b" && sha256sum -- *) >"$work/b.sums"
n=$(wc -l <"$work/a.sums")
if diff -u "$work/a.sums" "$work/b.sums" >"$work/diff"; then
  echo "same outputs: $n files identical between $base and $head"
else
  echo "outputs differ between $base and $head:"
  grep '^[-+][0-9a-f]' "$work/diff" | awk '{print $2}' | sort -u | sed 's/^/  /'
  exit 1
fi
