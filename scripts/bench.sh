#!/usr/bin/env bash
# Benchmarks: native (criterion), the CLI end to end and in batches, wasm in Node, and the page in Chromium,
# on the same hour of 200 Hz samples. Prints medians.
set -euo pipefail
cd "$(dirname "$0")/.."
# Every script records its figures here; the last step prints them as one table (scripts/bench-table.mjs).
mkdir -p target/bench
export BENCH_TABLE="$PWD/target/bench/table.jsonl"
rm -f "$BENCH_TABLE"
cargo bench -p footpath --bench pipeline -- --noplot
node -e '
  const fs = require("fs"), dir = "target/criterion/imu_pipeline_hour_200hz";
  console.log("native medians (criterion), 720000 samples:");
  for (const b of fs.readdirSync(dir).filter((d) => d !== "report")) {
    const ms = JSON.parse(fs.readFileSync(`${dir}/${b}/new/estimates.json`)).median.point_estimate / 1e6;
    console.log(`  ${b.padEnd(45)} ${ms.toFixed(1)} ms = ${(720000 / ms / 1e3).toFixed(2)} M samples/s`);
  }
  const sim = "target/criterion/simulate_10_min";
  console.log("native medians (criterion), simulating 10 minutes of walking:");
  for (const b of fs.readdirSync(sim).filter((d) => d !== "report")) {
    const ms = JSON.parse(fs.readFileSync(`${sim}/${b}/new/estimates.json`)).median.point_estimate / 1e6;
    console.log(`  ${b.padEnd(60)} ${ms.toFixed(1)} ms`);
  }
  const pf = "target/criterion/particle_filter_10000_on_500_walls";
  console.log("native medians (criterion), particle filter, 10,000 particles, 500 walls:");
  for (const b of fs.readdirSync(pf).filter((d) => d !== "report")) {
    const ms = JSON.parse(fs.readFileSync(`${pf}/${b}/new/estimates.json`)).median.point_estimate / 1e6;
    console.log(`  ${b.padEnd(60)} ${ms.toFixed(3)} ms` + (ms < 50 ? ` = ${(1000 / ms).toFixed(0)} steps/s` : ""));
  }'
cargo build --release --bin footpath
node scripts/bench-cli.mjs
bash scripts/build-wasm.sh
node scripts/bench.mjs
node scripts/bench-page.mjs
node scripts/bench-table.mjs
