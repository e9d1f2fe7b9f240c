#!/usr/bin/env bash
# Makes a tiled real-clip library for graph-build benchmarks: COPIES slightly varied
# copies (per-joint rotation offsets of about 1.5°, a time warp of ±10%; see
# crates/walkgen/src/tile.rs) of each of the 35 Bandai Namco clips, the way a studio's
# repeated takes look, cut by `mps extract`. 20 copies give about 12k primitives, 165
# about 100k.
#
#   scripts/make-tiled-library.sh COPIES [SEED] [DIR]
#
# The clips come from $MPS_MOCAP_DIR, else ../shared/mocap beside the repository
# (bandai_namco_1 and bandai_namco_2; they are read, never copied into the repository).
# Writes DIR/clips/STEM_KK.bvh and DIR/lib.mpslib (DIR defaults to
# bench/cache/tiled-COPIES, which git ignores) and prints the library's one-line
# summary. Needs the release binaries: cargo build --release -p mps-cli -p mps-walkgen
# (in $CARGO_TARGET_DIR, else target/).
set -euo pipefail
copies=${1:?usage: make-tiled-library.sh COPIES [SEED] [DIR]}
seed=${2:-1}
dir=${3:-bench/cache/tiled-$copies}
root=$(cd "$(dirname "$0")/.." && pwd)
mocap=${MPS_MOCAP_DIR:-$root/../shared/mocap}
bin=${CARGO_TARGET_DIR:-target}/release
for d in bandai_namco_1 bandai_namco_2; do
    [[ -d $mocap/$d ]] || { echo "error: $mocap/$d: no such folder (set MPS_MOCAP_DIR)" >&2; exit 2; }
done
rm -rf "$dir/clips"
mkdir -p "$dir"
"$bin/walkgen" tile --copies "$copies" --seed "$seed" -q -o "$dir/clips" "$mocap/bandai_namco_1" "$mocap/bandai_namco_2"
"$bin/mps" extract "$dir/clips" -o "$dir/lib.mpslib"
