//! `cargo bench`: the IMU pipeline's throughput on an hour of 200 Hz samples (the demo walk, tiled), against
//! the strapdown-only baseline in the same process. `npm run bench` prints the same for wasm in Node.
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

criterion_group!(benches, bench);
criterion_main!(benches);
