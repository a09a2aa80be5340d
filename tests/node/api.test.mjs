// The wasm API as a Node script uses it: flat typed arrays in and out, JSON settings, JS errors.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import footpath, { demoBytes } from './wasm-package.mjs';

const STEP_FIELDS = 8;

test('the demo walk tracks into flat typed arrays with documented layouts', () => {
  const rec = footpath.importCsv('short_walk.csv', demoBytes(), null);
  assert.equal(rec.imuCount, 1);
  const t = rec.track(null, undefined);
  const n = t.length;
  const pos = t.positionsM();
  assert.ok(pos instanceof Float64Array);
  assert.equal(pos.length, 3 * n);
  assert.ok(pos.every(Number.isFinite));
  assert.equal(t.stance().length, n);
  const steps = t.steps();
  assert.equal(steps.length % STEP_FIELDS, 0);
  const summary = t.summary();
  assert.equal(summary.steps, steps.length / STEP_FIELDS - 1);
  assert.ok(summary.distance_m > 20 && summary.distance_m < 27, `distance ${summary.distance_m}`);
  assert.ok(summary.misclosure.horizontal_m < 0.3, `misclosure ${summary.misclosure.horizontal_m}`);
  assert.match(rec.report().warnings[0], /205 rows repeated the previous timestamp/);
  assert.deepEqual(summary.warnings, []);
  assert.match(t.toCsv().split('\n')[0], /^time \(s\),x \(m\),y \(m\),z \(m\)/);
});

test('a path no person walks is named in the summary, as the CLI names it', () => {
  // The demo with its accelerometer X read 30 times too large (a wrong unit on one axis).
  const [head, ...rows] = new TextDecoder().decode(demoBytes()).trim().split('\n');
  const scaled = rows.map((line) => {
    const f = line.split(',');
    f[4] = String(Number(f[4]) * 30);
    return f.join(',');
  });
  const rec = footpath.importCsv('wrong-unit.csv', new TextEncoder().encode([head, ...scaled].join('\n')), null);
  const summary = rec.track(null, undefined).summary();
  assert.match(summary.warnings[0], /the tracked path is implausible: .* m\/s on average, faster than a sprint/);
});

test('the indoor preset is the defaults with HDE on, and HDE counts its updates', () => {
  const d = footpath.defaultSettings();
  const indoors = footpath.indoorSettings();
  assert.equal(d.ekf.hde_enabled, false);
  assert.equal(d.ekf.hde_base_deg, null);
  assert.equal(d.ekf.init_gyro_bias_from_rest, true);
  assert.deepEqual(indoors, { ...d, ekf: { ...d.ekf, hde_enabled: true } });
  const rec = footpath.importCsv('demo', demoBytes(), null);
  assert.equal(rec.track(d, undefined).summary().diagnostics.hde_updates, 0);
  const withHde = rec.track(indoors, undefined).summary();
  assert.ok(Number.isInteger(withHde.diagnostics.hde_updates));
  // A grid direction given as a number is taken; one that is not is named.
  rec.track({ ekf: { hde_enabled: true, hde_base_deg: 30 } }, undefined);
  assert.throws(() => rec.track({ ekf: { hde_threshold_deg: 60 } }, undefined), /ekf\.hde_threshold_deg/);
});

test('defaults carry the paper values and round-trip as JSON', () => {
  const s = footpath.defaultSettings();
  assert.equal(s.ekf.zupt_velocity_var_m2ps2, 0.01);
  assert.equal(s.ekf.hdr_threshold_deg, 5);
  assert.equal(s.ekf.gyro_noise_std_radps, 8.15e-4);
  assert.equal(s.stance.accel_min_mps2, 9.3);
  assert.equal(s.stance.gyro_max_dps, 20);
  const rec = footpath.importCsv('demo', demoBytes(), null);
  const a = rec.track(JSON.parse(JSON.stringify(s)), undefined).positionsM();
  const b = rec.track(null, undefined).positionsM();
  assert.deepEqual(a, b);
  s.stance.detector = 'paper';
  const c = rec.track(s, undefined).summary();
  assert.ok(c.steps > 10);
});

test('streaming in chunks gives the batch result', () => {
  const rec = footpath.importCsv('demo', demoBytes(), null);
  const batch = rec.track(null, undefined);
  const time = rec.timeS(), accel = rec.accelMps2(0), gyro = rec.gyroRadps(0);
  const dt = (time[time.length - 1] - time[0]) / (time.length - 1);
  const stream = new footpath.StreamTracker(null, 1 / 0.00251);
  const parts = [];
  for (let i = 0; i < time.length; i += 333) {
    const j = Math.min(time.length, i + 333);
    stream.push(time.subarray(i, j), accel.subarray(3 * i, 3 * j), gyro.subarray(3 * i, 3 * j));
    parts.push(stream.drainPositionsM());
  }
  stream.finish();
  parts.push(stream.drainPositionsM());
  const streamed = Float64Array.from(parts.flatMap((p) => Array.from(p)));
  assert.ok(dt > 0);
  assert.deepEqual(streamed, batch.positionsM());
});

/** A source over `bytes` as the worker's File is read: ranges asked for, at most `length` bytes each. */
function sourceOf(bytes, reads = []) {
  return new footpath.FileSource((offset, length) => {
    reads.push(length);
    return bytes.subarray(offset, offset + length);
  }, bytes.length);
}

test('a file tracked as it is read (trackStream) gives the whole-file result, bit for bit, read in slices', () => {
  const bytes = demoBytes();
  const rec = footpath.importCsv('demo.csv', bytes, null);
  const t = rec.trackWithProgress(null, undefined, () => {});
  const reads = [];
  const progress = [];
  const s = footpath.trackStream('demo.csv', sourceOf(bytes, reads), null, null, (done, total) => progress.push([done, total]));
  assert.equal(s.length, t.length);
  assert.deepEqual(s.timeS(), t.timeS());
  assert.deepEqual(s.positionsM(), t.positionsM());
  // Single precision where the page only draws: the same values, rounded.
  assert.deepEqual(s.positionStdM(), Float32Array.from(t.positionStdM()));
  assert.deepEqual(s.stanceStatistic(), Float32Array.from(t.stanceStatistic()));
  assert.deepEqual(s.stanceThreshold(), Float32Array.from(t.stanceThreshold()));
  assert.deepEqual(s.stance(), t.stance());
  assert.deepEqual(s.steps(), t.steps());
  assert.deepEqual(s.zuptTimesS(), t.updateTimesS('zupt'));
  assert.deepEqual(s.zuptNis(), t.updateNis('zupt'));
  const g = rec.gyroRadps(0);
  assert.deepEqual(s.gyroNormDps(), Float32Array.from({ length: g.length / 3 }, (_, i) => (180 / Math.PI) * Math.hypot(g[3 * i], g[3 * i + 1], g[3 * i + 2])));
  assert.deepEqual(s.summary(), t.summary());
  assert.deepEqual(s.report(), rec.report());
  assert.deepEqual(footpath.detectColumnMapIn('demo.csv', sourceOf(bytes)), footpath.detectColumnMap('demo.csv', bytes));
  // Never more than 1 MiB asked at a time; the file is read twice (its time column, then the samples) and a head.
  assert.ok(Math.max(...reads) <= 1 << 20);
  assert.ok(reads.reduce((a, b) => a + b, 0) <= 3 * bytes.length + (1 << 20));
  assert.deepEqual(progress.at(-1), [t.length, t.length]);
});

test('a streamed export (exportStream) is the whole-file CSV, byte for byte, in parts of about 4 MiB', () => {
  const bytes = demoBytes();
  const t = footpath.importCsv('demo.csv', bytes, null).track(null, undefined);
  for (const [format, whole] of [['trajectory-csv', t.toCsv()], ['steps-csv', t.stepsCsv()]]) {
    const parts = [];
    footpath.exportStream('demo.csv', sourceOf(bytes), null, null, format, (p) => parts.push(p));
    // A part is handed on once 4 MiB are written: at most that and the rows of one drain (4096 samples).
    assert.ok(parts.every((p) => p instanceof Uint8Array && p.length <= (6 << 20)));
    assert.equal(Buffer.concat(parts).toString('utf8'), whole, format);
  }
  assert.throws(() => footpath.exportStream('demo.csv', sourceOf(bytes), null, null, 'xlsx', () => {}), /unknown format "xlsx"/);
});

test('a streamed file that is bad, or a source that fails, throws what the whole-file import says', () => {
  const header = 'Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)';
  const bad = new TextEncoder().encode(`${header}\n0,1,2,3,0,0,1\n0.01,1,2,3,0,0,1\n0.02,1,x,3,0,0,1\n`);
  assert.throws(() => footpath.importCsv('walk.csv', bad, null), /walk\.csv:4:3/);
  assert.throws(() => footpath.trackStream('walk.csv', sourceOf(bad), null, null, () => {}), /walk\.csv:4:3/);
  const failing = new footpath.FileSource(() => { throw new Error('the file could not be read'); }, 100);
  assert.throws(() => footpath.trackStream('gone.csv', failing, null, null, () => {}), /gone\.csv: the file could not be read/);
  const one = new TextEncoder().encode(`${header}\n0,1,2,3,0,0,1\n`);
  assert.throws(() => footpath.trackStream('one.csv', sourceOf(one), null, null, () => {}), /one\.csv: needs at least 2 IMU samples, found 1/);
});

test('the streaming API shows each step tentatively before it drains, with the same values', () => {
  const rec = footpath.importCsv('short_walk.csv', demoBytes(), null);
  const batch = rec.track(null, undefined);
  const [time, accel, gyro] = [rec.timeS(), rec.accelMps2(0), rec.gyroRadps(0)];
  const stream = new footpath.StreamTracker(null, 1 / 0.0025);
  const seen = new Set();
  const drained = [];
  // 10 ms chunks at 400 Hz, as a live feed delivers them.
  for (let i = 0; i < time.length; i += 4) {
    const j = Math.min(time.length, i + 4);
    stream.push(time.subarray(i, j), accel.subarray(3 * i, 3 * j), gyro.subarray(3 * i, 3 * j));
    const d = stream.drainSteps();
    for (let k = 0; k < d.length; k += 8) drained.push(Array.from(d.subarray(k, k + 8)));
    const t = stream.tentativeStep();
    assert.ok(t.length === 0 || t.length === 8);
    if (t.length) seen.add(Array.from(t).join());
  }
  stream.finish();
  const d = stream.drainSteps();
  for (let k = 0; k < d.length; k += 8) drained.push(Array.from(d.subarray(k, k + 8)));
  assert.equal(drained.length * 8, batch.steps().length);
  // Every step that ended with a swing was shown first; the last stance closes at the end of the data.
  const early = drained.filter((s) => seen.has(s.join())).length;
  assert.ok(early >= drained.length - 1, `${early} of ${drained.length} steps shown tentatively`);
  assert.ok(seen.size > early, 'the demo walk has flicker: some tentative steps are withdrawn');
});

test('bad input throws a JS Error whose message names the place', () => {
  const header = 'Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)';
  const bad = new TextEncoder().encode(`${header}\n0,1,2,3,0,0,1\n-1,1,2,3,0,0,1\n`);
  assert.throws(() => footpath.importCsv('walk.csv', bad, null), (e) => e instanceof Error && /walk\.csv:3:1: time goes backwards/.test(e.message));
  assert.throws(() => footpath.importCsv('x.csv', new TextEncoder().encode('a,b\n1,2\n'), null), /no time column/);
  assert.throws(() => footpath.importCsv('demo', demoBytes(), { time: { sample_rate_hz: -5 }, imus: [] }), /sample_rate_hz/);
  const rec = footpath.importCsv('demo', demoBytes(), null);
  assert.throws(() => rec.track({ ekf: { hdr_threshold_deg: 'five' } }, undefined), /settings: invalid type/);
  assert.throws(() => rec.track(null, '{"version": 1, "imus": [{"imu": 0}]}'), /calibration file: missing field/);
  assert.throws(() => footpath.recordingFromArrays(new Float64Array(3), new Float64Array(3), new Float64Array(9)), /need 3 x 3 values/);
  const empty = footpath.recordingFromArrays(new Float64Array(0), new Float64Array(0), new Float64Array(0));
  assert.throws(() => empty.track(null, undefined), /need at least 2 samples/);
  assert.throws(() => new footpath.BenchInput(empty, 1000, 200).runPipeline(null), /need at least 2 samples/);
  const backwards = footpath.recordingFromArrays(Float64Array.of(0, 0.01, 0.005), new Float64Array(9).fill(3.3), new Float64Array(9));
  assert.throws(() => backwards.track(null, undefined), /does not increase/);
});

test('a calibration session calibrates in Node, and the file applies to a recording', () => {
  const session = footpath.simulateCalibrationSession(4);
  assert.equal(session.imuCount, 2);
  const cal = session.calibrate(null);
  const reports = cal.reports();
  assert.equal(reports.length, 2);
  for (const r of reports) {
    assert.equal(r.accel_model, 'upper-triangular');
    assert.ok(r.poses.every((p) => Math.abs(p.error_after_percent) < 0.1), 'every pose within 0.1 % of g');
    assert.ok(r.rotations.every((q) => q.error_after_deg < q.error_before_deg));
    assert.ok(r.accel_parameters.every((p) => Number.isFinite(p.value) && p.std > 0));
  }
  const segments = cal.segments();
  assert.equal(segments.poses.length, 24);
  assert.equal(cal.isStatic().length, session.length);
  const file = JSON.parse(cal.fileJson('2026-12-14'));
  assert.equal(file.date, '2026-12-14');
  assert.deepEqual(file.units, { accel: 'm/s^2', gyro: 'rad/s' });
  assert.equal(file.imus[1].residuals.accel_pose_error_percent.length, 24);
  // The file is accepted by track(); a session that is not one is refused with the reason.
  const t = session.track(null, cal.fileJson('2026-12-14'));
  assert.ok(t.positionsM().every(Number.isFinite));
  const flat = footpath.importCsv('demo', demoBytes(), null);
  assert.throws(() => flat.calibrate({ min_rotations: 3, colour: 1 }), /unknown field `colour`/);
  for (const o of [cal, session, t, flat]) o.free();
});

test('IMU/US on a recording: the fusion and the EKF range updates, with errors that name the problem', async () => {
  const { readFileSync } = await import('node:fs');
  const scene = readFileSync(new URL('../../www/scenes/type1-gait-lab.json', import.meta.url), 'utf8');
  const capture = footpath.simulatedCapture('type1-gait-lab.json', scene, 1, 0);
  const rec = footpath.importCapture('walk.bin', capture);
  const imu = rec.track(null, undefined);
  const fused = rec.trackImuUs(null, null, 'fusion', undefined);
  const steps = fused.ultrasoundSteps();
  assert.equal(steps.length, imu.summary().steps); // one per step after the standing start
  const used = steps.filter((s) => s.used);
  assert.ok(used.length >= 8, `${used.length} steps used ultrasound`);
  assert.ok(steps.filter((s) => !s.used).every((s) => typeof s.reason === 'string' && s.reason.length > 0));
  // Fusing an existing track gives the same walk without tracking again.
  assert.deepEqual(Array.from(rec.imuUsFusion(imu, null).positionsM()), Array.from(fused.positionsM()));
  // The paper's weighting is a setting away, and gives a different walk.
  const paper = rec.trackImuUs(null, { fusion: 'paper' }, 'fusion', undefined);
  assert.notDeepEqual(Array.from(paper.positionsM()), Array.from(fused.positionsM()));
  const ekf = rec.trackImuUs(null, null, 'ekf', undefined);
  const d = ekf.summary().diagnostics.range_aiding;
  assert.ok(d.updates >= 8 && d.mean_nis > 0, JSON.stringify(d));
  assert.equal(ekf.ultrasoundSteps(), null);
  assert.ok(Array.from(ekf.positionsM()).every(Number.isFinite));
  assert.throws(() => rec.trackImuUs(null, null, 'magic', undefined), /IMU\/US method: "magic"/);
  assert.throws(() => rec.trackImuUs(null, { settled_fixes: 0 }, 'fusion', undefined), /ultrasound\.settled_fixes/);
  const demo = footpath.importCsv('short_walk.csv', demoBytes(), null);
  assert.throws(() => demo.trackImuUs(null, null, 'fusion', undefined), /no ultrasound frames/);
});

test('IUP on a recording: the demo walk on its plan, deterministic, with errors that name the setting', async () => {
  const { readFileSync } = await import('node:fs');
  const plan = JSON.parse(readFileSync(new URL('../../www/demo/short_walk.plan.json', import.meta.url), 'utf8'));
  const t = footpath.importCsv('short_walk.csv', demoBytes(), null).track(null, undefined);
  const run = t.iup(plan, null, 1, true);
  const s = run.summary();
  assert.equal(s.steps, t.summary().steps);
  assert.deepEqual(s.map_violations, [0, 0]);
  assert.ok(Math.abs(s.distance_m - t.summary().distance_m) < 1, `IUP ${s.distance_m} m`);
  const pos = run.positionsM();
  assert.equal(pos.length, 3 * t.length);
  assert.ok(pos.every(Number.isFinite));
  // Every cloud, the start first; 1000 particles each (the default, not adaptive).
  const counts = run.particleCounts();
  assert.equal(counts.length, s.steps + 1);
  assert.ok(counts.every((c) => c === 1000));
  assert.equal(run.particlesXyM().length, 2 * 1000 * counts.length);
  // The transform puts the IMU walk's first step on the plan's start.
  const m = run.mapFromInput();
  assert.deepEqual(m.to_m, [plan.start.x_m, plan.start.y_m]);
  assert.equal(run.steps().length, s.steps);
  // Same seed, same run; no clouds kept when not asked.
  const again = t.iup(plan, null, 1, false);
  assert.deepEqual(Array.from(again.positionsM()), Array.from(pos));
  assert.equal(again.particleCounts().length, 0);
  assert.match(run.toCsv().split('\n')[0], /^time \(s\),x \(m\),y \(m\)/);
  // Errors name the place.
  assert.throws(() => t.iup({ ...plan, start: undefined }, null, 1, false), /map\.start: the plan has no start/);
  assert.throws(() => t.iup({ walls: [[0, 0, 0, 0]], start: plan.start }, null, 1, false), /map\.walls\[0\]/);
  assert.throws(() => t.iup(plan, { particles: 0 }, 1, false), /particles\.particles/);
  assert.throws(() => t.iup(plan, { partikles: 10 }, 1, false), /particles: unknown field `partikles`/);
});

test('footprint errors: a walk against its own footsteps is exact, and bad files are named', () => {
  const t = footpath.importCsv('short_walk.csv', demoBytes(), null).track(null, undefined);
  const steps = t.steps();
  const pos = t.positionsM();
  // Footprints where the walk itself has them, turned by 90° and moved: the §3.1 alignment undoes that.
  let idx = 'strideIndex,timestamp\n', gcp = 'stride_no,gcp_x_m,gcp_y_m\n';
  for (let k = 0; k < steps.length / STEP_FIELDS; k++) {
    const i = steps[k * STEP_FIELDS];
    idx += `${i},${steps[k * STEP_FIELDS + 1]}\n`;
    gcp += `${k},${5 - pos[3 * i + 1]},${2 + pos[3 * i]}\n`;
  }
  const enc = (s) => new TextEncoder().encode(s);
  const e = t.footprintErrors('idx.csv', enc(idx), 'gcp.csv', enc(gcp));
  assert.ok(e.first_step.max_m < 1e-9, `max ${e.first_step.max_m}`);
  // Nothing to budget on an exact walk.
  const u = e.budget;
  assert.ok(Math.abs(u.stride_length_bias_m) < 1e-9 && u.stride_direction_rms_deg < 1e-6, JSON.stringify(u));
  assert.ok(u.mean_with_true_directions_m < 1e-9 && u.mean_with_true_lengths_m < 1e-9, JSON.stringify(u));
  assert.equal(e.truth_in_nav_m.length, steps.length / STEP_FIELDS);
  assert.ok(Math.abs(e.truth_in_nav_m[3][0] - pos[3 * steps[3 * STEP_FIELDS]]) < 1e-9);
  assert.throws(() => t.footprintErrors('gcp.csv', enc(gcp), undefined, undefined), /no column `strideIndex`/);
  assert.throws(() => t.footprintErrors('idx.csv', enc('strideIndex,gcpX,gcpY\n99999999,0,0\n1,1,1\n'), undefined, undefined), /footprint 0 is at sample 99999999/);
});

test('the page\'s first module (core) gives the whole API\'s results, bit for bit, and has no lab exports', async () => {
  const { loadCore } = await import('./wasm-package.mjs');
  const core = await loadCore();
  const whole = footpath.importCsv('short_walk.csv', demoBytes(), null).track(null, undefined);
  const first = core.importCsv('short_walk.csv', demoBytes(), null).track(null, undefined);
  assert.deepEqual(Array.from(first.positionsM()), Array.from(whole.positionsM()));
  assert.deepEqual(Array.from(first.steps()), Array.from(whole.steps()));
  assert.deepEqual(first.summary(), whole.summary());
  assert.equal(first.toCsv(), whole.toCsv());
  assert.deepEqual(core.defaultSettings(), footpath.defaultSettings());
  assert.equal(core.version(), footpath.version());
  // Calibration files and ultrasound are the whole API's: the first module says so, naming the setting.
  assert.throws(() => core.importCsv('short_walk.csv', demoBytes(), null).track(null, '{}'), /^Error: calibration: footpath_core/);
  // Errors name the place in either.
  assert.throws(() => core.importCsv('bad.csv', new TextEncoder().encode('Time (s),x\n0,1\n'), null), /bad\.csv/);
  for (const name of ['simulateTrial', 'simulatedCapture', 'simulateCalibrationSession', 'parseFloorPlan', 'importCapture',
    'LiveSession', 'ParticleBench', 'BenchInput']) {
    assert.equal(core[name], undefined, `${name} is not in the first module`);
  }
  assert.equal(core.RawTrajectory.prototype.iup, undefined);
  for (const m of ['calibrate', 'imuUsFusion', 'trackImuUs', 'toFootpathCsv']) assert.equal(core.RawRecording.prototype[m], undefined, m);
  assert.equal(core.RawTrajectory.prototype.ultrasoundSteps, undefined);
});
