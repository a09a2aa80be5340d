// The npm package: `npm pack` gives a tarball that installs into an empty project, where a script tracks a
// recording from disk and a TypeScript example type-checks against the package's types (`tsc --noEmit`).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readdirSync, rmSync, writeFileSync, copyFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

const root = new URL('../../', import.meta.url).pathname;
const run = (cmd, args, cwd) => execFileSync(cmd, args, { cwd, encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });

test('the packed package installs, tracks a file from Node and type-checks', () => {
  run(process.execPath, [`${root}scripts/build-package.mjs`, '--pack'], root);
  const packed = join(root, 'target/npm/footpath');
  const tarball = readdirSync(packed).find((f) => f.endsWith('.tgz'));
  assert.ok(tarball, 'npm pack wrote a tarball');
  const project = mkdtempSync(join(tmpdir(), 'footpath-package-'));
  try {
    writeFileSync(join(project, 'package.json'), JSON.stringify({ name: 'uses-footpath', private: true, type: 'module' }));
    run('npm', ['install', '--offline', '--no-audit', '--no-fund', '--ignore-scripts', join(packed, tarball)], project);
    copyFileSync(join(root, 'tests/fixtures/formats/pyshoe.csv'), join(project, 'walk.csv'));
    writeFileSync(join(project, 'example.mjs'), `import { readFileSync } from 'node:fs';
import { importCsv } from 'footpath';
const rec = importCsv('walk.csv', readFileSync('walk.csv'), null);
const t = rec.track(null, undefined);
console.log(JSON.stringify({ steps: t.summary().steps, samples: t.positionsM().length / 3 }));
`);
    const out = JSON.parse(run(process.execPath, ['example.mjs'], project));
    assert.equal(out.samples, 1000);
    assert.ok(out.steps >= 1, `steps ${out.steps}`);

    writeFileSync(join(project, 'example.ts'), `import { readFileSync } from 'node:fs';
import { importCsv, type RawRecording, type RawTrajectory, type Summary, type ImportReport, type Step } from 'footpath';
const rec: RawRecording = importCsv('walk.csv', readFileSync('walk.csv'), null);
const t: RawTrajectory = rec.track(null, undefined);
const xyz: Float64Array = t.positionsM();
const summary: Summary = t.summary();
const metres: number = summary.distance_m + summary.misclosure.horizontal_m;
const nis: number | null = summary.diagnostics.zupt_mean_nis;
const report: ImportReport = rec.report();
const notes: string[] = report.notes;
const firstStep: Step | undefined = t.stepList()[0];
console.log(xyz.length, metres, nis, notes.length, firstStep?.length_m);
`);
    // Node's own types are not installed (offline): the example declares the one it uses.
    writeFileSync(join(project, 'node-fs.d.ts'), "declare module 'node:fs' { export function readFileSync(path: string): Uint8Array; }\n");
    writeFileSync(join(project, 'tsconfig.json'), JSON.stringify({
      compilerOptions: { module: 'nodenext', moduleResolution: 'nodenext', target: 'es2022', strict: true, noEmit: true, types: [] },
      files: ['node-fs.d.ts', 'example.ts'],
    }));
    run(process.execPath, [join(root, 'node_modules/typescript/bin/tsc'), '-p', project], project);
    // A type error is found: the types are the API's, not `any` everywhere.
    writeFileSync(join(project, 'example.ts'), "import { importCsv } from 'footpath';\nconst n: number = importCsv('a', new Uint8Array(), null);\n");
    assert.throws(() => run(process.execPath, [join(root, 'node_modules/typescript/bin/tsc'), '-p', project], project));
    // And the JSON results are typed too: a summary's distance is a number, not a string.
    writeFileSync(join(project, 'example.ts'), "import { importCsv } from 'footpath';\nconst s: string = importCsv('a', new Uint8Array(), null).track(null, undefined).summary().distance_m;\n");
    assert.throws(() => run(process.execPath, [join(root, 'node_modules/typescript/bin/tsc'), '-p', project], project));
  } finally {
    rmSync(project, { recursive: true, force: true });
  }
});
