#!/bin/sh
# Regenerates the committed artifacts of fixtures/compat/ (one of each kind, at the
# current format versions) from the fixture clip walk_normal.bvh. Run from the
# repository root after a format version bump, keeping the previous files as
# fixtures/compat/v<N>/ if the new build still has to read or refuse them.
#   MPS=target/release/mps scripts/make-compat-fixtures.sh
set -eu
MPS=${MPS:-target/release/mps}
OUT=fixtures/compat
mkdir -p "$OUT"
"$MPS" extract fixtures/walks/walk_normal.bvh --fps 15 -o "$OUT/walk.mpslib" -q
"$MPS" graph "$OUT/walk.mpslib" -o "$OUT/walk.mpsgraph" -q
"$MPS" plan "$OUT/walk.mpsgraph" --route line:length=3 -o "$OUT/walk.mpsplan" -q
for f in "$OUT"/walk.*; do "$MPS" inspect "$f" --json | head -c 200; echo; done
