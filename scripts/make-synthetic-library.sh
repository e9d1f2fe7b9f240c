#!/usr/bin/env bash
# Makes a synthetic primitive library of about N primitives with the walk generator, for
# graph-build benchmarks (SPEC §6): walkgen writes BVH clips of 10 s (about 23 primitives
# each at 30 fps), `mps extract` cuts them.
#
#   scripts/make-synthetic-library.sh N [SEED] [DIR]
#
# Writes DIR/clips/*.bvh and DIR/lib.mpslib (DIR defaults to bench/cache/synthetic-N,
# which git ignores) and prints the library's one-line summary. Needs the release
# binaries: cargo build --release -p mps-cli -p mps-walkgen (in $CARGO_TARGET_DIR, else
# target/).
set -euo pipefail
n=${1:?usage: make-synthetic-library.sh N [SEED] [DIR]}
seed=${2:-1}
dir=${3:-bench/cache/synthetic-$n}
bin=${CARGO_TARGET_DIR:-target}/release
per_clip=22
clips=$(( (n + per_clip - 1) / per_clip ))
rm -rf "$dir/clips"
mkdir -p "$dir"
"$bin/walkgen" library --clips "$clips" --seconds 10 --seed "$seed" -q -o "$dir/clips"
"$bin/mps" extract "$dir/clips" -o "$dir/lib.mpslib"
