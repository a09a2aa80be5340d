#!/usr/bin/env bash
# Supply chain (issue 26): the crates' licences, duplicate and wildcard versions and sources (cargo deny, deny.toml),
# and the npm packages the page ships (npm audit --omit=dev: the page ships none, everything is a dev dependency).
# cargo-deny is installed from crates.io on first use (about 5 minutes to build). The RustSec advisories need a
# clone of its database from GitHub, which these machines cannot reach: they run only where it already is.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! cargo deny --version >/dev/null 2>&1; then
  echo "[supply-chain] installing cargo-deny (once)"
  cargo install --locked --quiet cargo-deny@0.22.2
fi
cargo deny --log-level error check licenses bans sources
if [ -d "${CARGO_HOME:-$HOME/.cargo}/advisory-dbs" ]; then
  cargo deny --log-level error check --disable-fetch advisories
else
  echo "[supply-chain] RustSec advisory database absent (it is fetched from GitHub): advisories not checked"
fi
npm audit --omit=dev
