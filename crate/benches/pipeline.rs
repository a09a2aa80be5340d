//! `cargo bench`: the IMU pipeline's throughput on an hour of 200 Hz samples (the demo walk, tiled), against
//! the strapdown-only baseline in the same process, and the simulator on 10 minutes of walking. `npm run bench`
//! prints the same for wasm in Node.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use footpath::calibration::calibrate_and_average;
use footpath::recording::import_csv;
use footpath::tracker::{strapdown_only, tiled, track, TrackerSettings};
use std::hint::black_box;

const HOUR_AT_200_HZ: usize = 200 * 3600;

fn bench(c: &mut Criterion) {
    let demo = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../www/demo/short_walk.csv"
    ))
    .unwrap();
    let (rec, _) = import_csv("demo", &demo, None).unwrap();
    let hour = tiled(
        &calibrate_and_average(&rec, None).unwrap(),
        HOUR_AT_200_HZ,
        200.0,
    );
    let settings = TrackerSettings::default();
    let mut g = c.benchmark_group("imu_pipeline_hour_200hz");
    g.sample_size(10);
    g.throughput(Throughput::Elements(HOUR_AT_200_HZ as u64));
    g.bench_function("full pipeline (stance + INS + EKF + steps)", |b| {
        b.iter(|| {
            black_box(
                track(black_box(&hour), None, &settings)
                    .unwrap()
                    .steps
                    .len(),
            )
        })
    });
    let mut exact = settings.clone();
    exact.ekf.zupt_max_rate_hz = 0.0;
    exact.ekf.covariance_window_samples = 1;
    g.bench_function("paper schedule (ZUPT and P every sample)", |b| {
        b.iter(|| black_box(track(black_box(&hour), None, &exact).unwrap().steps.len()))
    });
    g.bench_function("baseline: strapdown only", |b| {
        b.iter(|| black_box(strapdown_only(black_box(&hour), 9.80665)))
    });
    g.finish();
}

/// Simulating 10 minutes of walking (Type 1 laps, every sensor on), against a baseline that only plans the walk
/// and evaluates the foot poses, in the same process.
fn bench_simulator(c: &mut Criterion) {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../www/scenes/type1-gait-lab.json"
    );
    let mut scene =
        footpath::simulator::Scene::from_json(p, &std::fs::read_to_string(p).unwrap()).unwrap();
    scene.path.laps = 65;
    let sim = footpath::simulator::simulate(&scene, 1).unwrap();
    let minutes = sim.recording.duration_s() / 60.0;
    assert!((9.5..11.0).contains(&minutes), "{minutes} min");
    let mut g = c.benchmark_group("simulate_10_min");
    g.sample_size(10);
    g.bench_function(
        "simulate (walker + 2 IMUs + proximity + ultrasound + truth)",
        |b| {
            b.iter(|| {
                black_box(
                    footpath::simulator::simulate(black_box(&scene), 1)
                        .unwrap()
                        .recording
                        .len(),
                )
            })
        },
    );
    let mut poses_only = scene.clone();
    poses_only.sensors.ideal = true;
    poses_only.sensors.imu_count = 1;
    poses_only.sensors.proximity.enabled = false;
    poses_only.sensors.ultrasound.enabled = false;
    g.bench_function(
        "baseline: ideal single IMU, no proximity or ultrasound",
        |b| {
            b.iter(|| {
                black_box(
                    footpath::simulator::simulate(black_box(&poses_only), 1)
                        .unwrap()
                        .recording
                        .len(),
                )
            })
        },
    );
    g.finish();
}

criterion_group!(benches, bench, bench_simulator);
criterion_main!(benches);
