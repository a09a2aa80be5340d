#!/usr/bin/env bash
# Build the release wasm and its JS bindings into www/pkg (ES module, used by the page and by Node).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --quiet --release --target wasm32-unknown-unknown -p footpath --lib
rm -rf www/pkg
wasm-bindgen --target web --no-typescript --out-dir www/pkg target/wasm32-unknown-unknown/release/footpath.wasm
# Optimise with binaryen from npm (Debian's wasm-opt 108 corrupts the externref table: TOOLCHAIN.md).
node_modules/.bin/wasm-opt -O3 --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
  --enable-reference-types --enable-multivalue --enable-mutable-globals --enable-simd \
  www/pkg/footpath_bg.wasm -o www/pkg/footpath_bg.wasm
printf '[build] www/pkg/footpath_bg.wasm: %s bytes\n' "$(stat -c %s www/pkg/footpath_bg.wasm)"
# The page's plotting library (uPlot, MIT) from node_modules, served from the page's own origin.
mkdir -p www/vendor
cp node_modules/uplot/dist/uPlot.esm.js node_modules/uplot/dist/uPlot.min.css www/vendor/
cp node_modules/uplot/LICENSE www/vendor/uPlot-LICENSE.txt
