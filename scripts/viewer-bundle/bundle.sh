#!/usr/bin/env bash
# Regenerates vendor/three/three.min.js and THREE-LICENSE from npm:
# three.js and esbuild at the versions pinned in package-lock.json, the exports listed in
# entry.js, one minified classic script that defines the global MPS_THREE. Run once after
# changing entry.js or the pinned three; the output is committed, so neither building mps
# nor running its tests needs npm.
set -euo pipefail
cd "$(dirname "$0")"
npm ci --no-audit --no-fund --silent
out=../../vendor/three
version=$(node -p "require('./node_modules/three/package.json').version")
node_modules/.bin/esbuild entry.js --bundle --minify --format=iife --global-name=MPS_THREE \
  --target=es2020 --legal-comments=eof --outfile="$out/three.min.js" \
  --banner:js="/* three.js $version (npm three@$version, MIT licence: THREE-LICENSE beside this file), bundled by scripts/viewer-bundle/bundle.sh */"
cp node_modules/three/LICENSE "$out/THREE-LICENSE"
echo "three $version: $(wc -c <"$out/three.min.js") bytes in $out/three.min.js"
