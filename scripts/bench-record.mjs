// One row of `npm run bench`'s closing table: each benchmark script appends what it measured to the file
// named by BENCH_TABLE (JSON lines), and scripts/bench-table.mjs prints them as one table. Without
// BENCH_TABLE (a script run alone) nothing is recorded.
import { appendFileSync } from 'node:fs';

/** `what` measured as `value` `unit`, against `target` (a number, with `better` 'higher' or 'lower'; or null). */
export function record(what, value, unit, target = null, better = 'higher') {
  if (!process.env.BENCH_TABLE) return;
  appendFileSync(process.env.BENCH_TABLE, `${JSON.stringify({ what, value, unit, target, better })}\n`);
}
