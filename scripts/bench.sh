#!/usr/bin/env bash
# Benchmarks: native (criterion) and wasm in Node, on the same hour of 200 Hz samples.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo bench -p footpath --bench pipeline -- --noplot
bash scripts/build-wasm.sh
node scripts/bench.mjs
