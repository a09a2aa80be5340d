#!/usr/bin/env bash
# Build the release wasm (crate/wasm, the crate footpath-wasm) and its JS bindings into www/pkg (ES modules, used by the page and by Node):
# - footpath.js + footpath_bg.wasm: the whole API (the Node package, and the page's lab panels);
# - footpath_core.js + footpath_core_bg.wasm: import, tracking, IMU/US and exports only (no `lab` feature),
#   which the page's worker loads first so the first trajectory waits for the smaller module.
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/wasm32-unknown-unknown/release
rm -rf www/pkg
# $1: output name, then cargo's feature flags.
build() {
  local name=$1
  shift
  cargo build --quiet --release --target wasm32-unknown-unknown -p footpath-wasm --lib "$@"
  cp "$out/footpath_wasm.wasm" "$out/$name.wasm"
  wasm-bindgen --target web --no-typescript --out-dir www/pkg "$out/$name.wasm"
  # Optimise with binaryen from npm (Debian's wasm-opt 108 corrupts the externref table: TOOLCHAIN.md).
  node_modules/.bin/wasm-opt -O3 --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
    --enable-reference-types --enable-multivalue --enable-mutable-globals --enable-simd \
    "www/pkg/${name}_bg.wasm" -o "www/pkg/${name}_bg.wasm"
  printf '[build] www/pkg/%s_bg.wasm: %s bytes\n' "$name" "$(stat -c %s "www/pkg/${name}_bg.wasm")"
}
build footpath_core --no-default-features
build footpath
# The page's plotting library (uPlot, MIT) from node_modules, served from the page's own origin.
mkdir -p www/vendor
cp node_modules/uplot/dist/uPlot.esm.js node_modules/uplot/dist/uPlot.min.css www/vendor/
cp node_modules/uplot/LICENSE www/vendor/uPlot-LICENSE.txt
