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
step "native tests"
cargo test --quiet --release
step "wasm tests in Node and headless Chromium (profile wasm-test: optimised, debug assertions on)"
cargo test --profile wasm-test --target wasm32-unknown-unknown -p footpath -p footpath-wasm --lib --test '*'
step "release wasm"
bash scripts/build-wasm.sh
step "JS tests (Node)"
node --test tests/node/
step "Playwright end-to-end tests (Chromium)"
node --test --test-concurrency=1 tests/e2e/
step "all passed"
