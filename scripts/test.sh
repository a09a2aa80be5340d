#!/usr/bin/env bash
# Every gate, in order; exits non-zero on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
step() { printf '\n[test] %s\n' "$*"; }
export CHROMEDRIVER=/usr/bin/chromedriver
export WASM_BINDGEN_TEST_TIMEOUT=120

step "cargo fmt --check"
cargo fmt --all --check
step "clippy (native)"
cargo clippy --quiet --all-targets -- -D warnings
step "clippy (wasm32)"
cargo clippy --quiet --target wasm32-unknown-unknown -p footpath -p footpath-wasm --lib --test '*' -- -D warnings
step "clippy (wasm32, the page's first module: no lab feature)"
cargo clippy --quiet --target wasm32-unknown-unknown -p footpath-wasm --lib --no-default-features -- -D warnings
step "supply chain: licences, bans and sources of the crates, npm audit (scripts/supply-chain.sh)"
bash scripts/supply-chain.sh
step "native tests"
cargo test --quiet --release
# A 20 s smoke run per parser's fuzz target, where a nightly toolchain and cargo-fuzz are present (docs/RELIABILITY.md).
if cargo +nightly fuzz --version >/dev/null 2>&1; then
  step "fuzz smoke runs (20 s a target)"
  for target in decoder csv_import footpath_format json_inputs svg_plan; do
    log="target/fuzz-$target.log"
    (cd crate/fuzz && mkdir -p "corpus/$target" && cargo +nightly fuzz run -O "$target" "corpus/$target" "seeds/$target" \
      -- -max_total_time=20 -rss_limit_mb=512 -timeout=10) >"$log" 2>&1 \
      || { tail -40 "$log"; echo "fuzz: $target failed (crate/fuzz/artifacts/$target)"; exit 1; }
    echo "$target: $(grep -E '^Done' "$log")"
  done
else
  step "fuzz smoke runs skipped: no nightly toolchain with cargo-fuzz here"
fi
step "wasm tests in Node and headless Chromium (profile wasm-test: optimised, debug assertions on)"
cargo test --profile wasm-test --target wasm32-unknown-unknown -p footpath -p footpath-wasm --lib --test '*'
step "release wasm"
bash scripts/build-wasm.sh
step "JS tests (Node)"
node --test tests/node/
step "Playwright end-to-end tests (Chromium)"
node --test --test-concurrency=1 tests/e2e/
step "all passed"
