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

/// The particle filter (§2.6): 10,000 particles on a 500-wall floor plan, one step = propagation + wall tests +
/// resampling + clustering. Baseline in the same process: propagation without a map.
fn bench_particles(c: &mut Criterion) {
    use footpath::map::particles::{ParticleSettings, Particles, WallIndex};
    use rand::SeedableRng;
    // A 50 m x 50 m grid of rooms, 2.5 m apart, 2 m walls with 0.5 m doors: 400 + 100 walls.
    let mut plan = footpath::map::FloorPlan::default();
    for i in 0..20 {
        for j in 0..20 {
            let (x, y) = (2.5 * j as f64 + 0.25, 2.5 * i as f64);
            plan.walls.push([x, y, x + 2.0, y]);
        }
    }
    for k in 0..100 {
        let (x, y) = (2.5 * (k % 20) as f64, 2.5 * (k / 20) as f64 + 0.25);
        plan.walls.push([x, y, x, y + 2.0]);
    }
    assert_eq!(plan.walls.len(), 500);
    let index = WallIndex::new(&plan, 1.0);
    let settings = ParticleSettings {
        particles: 10_000,
        ..Default::default()
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let start = Particles::new([1.25, 1.25], 0.1, 2.0, &settings, &mut rng).unwrap();
    let mut g = c.benchmark_group("particle_filter_10000_on_500_walls");
    g.sample_size(20);
    g.throughput(Throughput::Elements(1));
    let empty = WallIndex::new(&footpath::map::FloorPlan::default(), 1.0);
    for (name, walls) in [
        ("one step (propagate + walls + resample + cluster)", &index),
        ("baseline: the same step without walls", &empty),
    ] {
        g.bench_function(name, |b| {
            let mut p = start.clone();
            let mut k = 0u32;
            b.iter(|| {
                k += 1;
                // A fresh cloud every 64 steps keeps its spread like a walk's; walk back and forth.
                if k.is_multiple_of(64) {
                    p = start.clone();
                }
                let turn = if (k / 8).is_multiple_of(2) { 1.0 } else { -1.0 };
                black_box(
                    p.step([0.7 * turn, 0.0], walls, &settings, &mut rng)
                        .estimate_m,
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench, bench_simulator, bench_particles);
criterion_main!(benches);
