#!/usr/bin/env bash
# Install everything Footpath needs that a fresh Debian 12 machine with rustup, Node 20 and npm lacks.
# Idempotent and cheap when everything is present. See ../shared/TOOLCHAIN.md for the traps avoided here.
set -euo pipefail
cd "$(dirname "$0")/.."

say() { printf '[setup] %s\n' "$*"; }

# 1. Rust: the wasm32 target and the fmt/clippy components.
if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  say "adding the wasm32-unknown-unknown target"
  rustup target add wasm32-unknown-unknown
fi
for c in rustfmt clippy; do
  if ! rustup component list --installed | grep -q "^$c"; then
    say "adding rustup component $c"
    rustup component add "$c"
  fi
done

# 2. wasm-bindgen CLI, pinned to exactly the version in Cargo.lock.
if [ ! -f Cargo.lock ]; then cargo generate-lockfile; fi
want=$(awk '/^name = "wasm-bindgen"$/{getline; gsub(/version = |"/,""); print; exit}' Cargo.lock)
have=$(wasm-bindgen --version 2>/dev/null | awk '{print $2}' || true)
if [ "$have" != "$want" ]; then
  say "installing wasm-bindgen-cli $want (have: ${have:-none}); takes a few minutes once"
  # Not --locked: the crate's shipped lockfile pins a yanked webpki-roots (TOOLCHAIN.md).
  cargo install wasm-bindgen-cli --version "$want" --force
fi

# 3. npm packages (playwright-core, binaryen's wasm-opt, uplot) from package-lock.json.
if [ ! -d node_modules ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  say "installing npm packages"
  npm ci --no-audit --no-fund
fi

# 4. Debian's Chromium and ChromeDriver for the browser tests (never a downloaded browser).
if [ ! -x /usr/bin/chromium ] || [ ! -x /usr/bin/chromedriver ]; then
  say "installing chromium and chromium-driver with apt"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends chromium chromium-driver
fi

# 5. Debian's AVR toolchain and simavr for the firmware build and its test (firmware/).
if ! command -v avr-g++ >/dev/null || [ ! -f /usr/include/simavr/sim_avr.h ] || [ ! -f /usr/include/libelf.h ]; then
  say "installing gcc-avr, avr-libc, simavr and libelf with apt"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends gcc-avr binutils-avr avr-libc \
    simavr libsimavr-dev libelf-dev gcc libc6-dev make
fi
say "ready"
