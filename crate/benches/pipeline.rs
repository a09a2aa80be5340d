//! `cargo bench`: the IMU pipeline's throughput on an hour of 200 Hz samples (the demo walk, tiled), against
//! the strapdown-only baseline in the same process, and the simulator on 10 minutes of walking. `npm run bench`
//! prints the same for wasm in Node.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use footpath::calibration::calibrate_and_average;
use footpath::estimator::{track, TrackerSettings};
use footpath::eval::bench::{strapdown_only, tiled};
use footpath::recording::import_csv;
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
    // The same with the gain's covariance reported (no consider covariance, `ekf.consider_gyro_bias_std_dps` 0):
    // what the honest covariance costs.
    let mut gain_only = settings.clone();
    gain_only.ekf.consider_gyro_bias_std_dps = 0.0;
    g.bench_function("full pipeline, the gain's covariance reported", |b| {
        b.iter(|| {
            black_box(
                track(black_box(&hour), None, &gain_only)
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
        footpath::eval::simulator::Scene::from_json(p, &std::fs::read_to_string(p).unwrap())
            .unwrap();
    scene.path.laps = 65;
    let sim = footpath::eval::simulator::simulate(&scene, 1).unwrap();
    let minutes = sim.recording.duration_s() / 60.0;
    assert!((9.5..11.0).contains(&minutes), "{minutes} min");
    let mut g = c.benchmark_group("simulate_10_min");
    g.sample_size(10);
    g.bench_function(
        "simulate (walker + 2 IMUs + proximity + ultrasound + truth)",
        |b| {
            b.iter(|| {
                black_box(
                    footpath::eval::simulator::simulate(black_box(&scene), 1)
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
                    footpath::eval::simulator::simulate(black_box(&poses_only), 1)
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
/// resampling + clustering, on a walk round a loop of corridors through two 0.5 m doors. Baselines in the same
/// process: the same walk without the plan, and the plain O(N²) clustering of the same cloud.
fn bench_particles(c: &mut Criterion) {
    use footpath::systems::iup::clustering::potentials_exact;
    use footpath::systems::iup::particle_settings::ParticleSettings;
    use footpath::systems::iup::particles::Particles;
    use footpath::systems::iup::walls::WallIndex;
    use rand::SeedableRng;
    let plan = footpath::systems::iup::room_grid_500_walls();
    assert_eq!(plan.walls.len(), 500);
    let (start_xy, steps) = footpath::systems::iup::room_grid_lap();
    let index = WallIndex::new(&plan, 1.0);
    let settings = ParticleSettings {
        particles: 10_000,
        ..Default::default()
    };
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
    let start = Particles::new(start_xy, 0.1, 2.0, &settings, &mut rng).unwrap();
    let mut g = c.benchmark_group("particle_filter_10000_on_500_walls");
    g.sample_size(20);
    g.throughput(Throughput::Elements(1));
    let empty = WallIndex::new(&footpath::systems::iup::FloorPlan::default(), 1.0);
    for (name, walls) in [
        ("one step (propagate + walls + resample + cluster)", &index),
        ("baseline: the same step without walls", &empty),
    ] {
        g.bench_function(name, |b| {
            let mut p = start.clone();
            let mut k = 0;
            b.iter(|| {
                k = (k + 1) % steps.len();
                // Each lap starts from a fresh cloud at the start.
                if k == 0 {
                    p = start.clone();
                }
                black_box(p.step(steps[k], walls, &settings, &mut rng).estimate_m)
            })
        });
    }
    // The whole IUP system on one lap (run_iup: the walk put on the plan, every step filtered), with the
    // filter's own estimates and with the fixed-lag smoother's.
    let (pose, lap_walk) = footpath::systems::iup::room_grid_lap_walk();
    for (name, lag) in [
        ("lap through run_iup, filter estimates (per lap)", 0),
        ("lap through run_iup, smoothed over 20 steps (per lap)", 20),
    ] {
        let s = ParticleSettings {
            smoothing_lag_steps: lag,
            ..settings.clone()
        };
        g.throughput(Throughput::Elements(lap_walk.steps.len() as u64 - 1));
        g.bench_function(name, |b| {
            b.iter(|| {
                let run =
                    footpath::systems::iup::run::run_iup(&lap_walk, &plan, &pose, &s, 1, false)
                        .unwrap();
                black_box(run.trajectory.steps.len())
            })
        });
    }
    g.throughput(Throughput::Elements(1));
    // The cloud half-way round, for the clustering comparison.
    let mut p = start.clone();
    for s in &steps[..steps.len() / 2] {
        p.step(*s, &index, &settings, &mut rng);
    }
    g.sample_size(10);
    g.bench_function("clustering: O(N^2) potentials of the same cloud", |b| {
        b.iter(|| black_box(potentials_exact(&p.x_m, &p.y_m, settings.cluster_radius_m)[0]))
    });
    g.bench_function("clustering: binned (as in a step)", |b| {
        b.iter(|| {
            black_box(footpath::systems::iup::clustering::cluster_binned(
                &p.x_m,
                &p.y_m,
                settings.cluster_radius_m,
                settings.cluster_cutoff.max(1e-3),
                settings.cluster_radius_m / 10.0,
            ))
        })
    });
    g.finish();
}

/// The stages of `footpath track --out` on the hour as CSV text (the demo walk's every other row on a regular
/// 200 Hz clock, as `scripts/bench-cli.mjs` writes it), each alone in memory: the pass over the time column,
/// reading every sample, filtering (the tracker), and formatting the 16-column trajectory. Their sum over two
/// cores bounds the CLI's speed.
fn bench_cli_stages(c: &mut Criterion) {
    use footpath::export::{Formatter, TrajectoryColumns};
    use footpath::recording::csv_import::{CsvRows, CsvSample};
    let demo = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../www/demo/short_walk.csv"
    ))
    .unwrap();
    let mut lines = demo.trim().lines();
    let header = lines.next().unwrap();
    let rows: Vec<&str> = lines
        .step_by(2)
        .map(|l| &l[l.find(',').unwrap()..])
        .collect();
    let mut text = format!("{header}\n");
    for k in 0..HOUR_AT_200_HZ {
        text.push_str(&format!(
            "{:.3}{}\n",
            k as f64 * 0.005,
            rows[k % rows.len()]
        ));
    }
    let bytes = text.into_bytes();
    let mut g = c.benchmark_group("cli_stages_hour_200hz");
    g.sample_size(10);
    g.throughput(Throughput::Elements(HOUR_AT_200_HZ as u64));
    let read = |times_only: bool| {
        let mut rows = CsvRows::open("hour.csv", &bytes[..], None).unwrap();
        if times_only {
            rows = rows.times_only();
        }
        let (mut s, mut n) = (CsvSample::default(), 0);
        while rows.next_sample(&mut s).unwrap() {
            n += 1;
        }
        n
    };
    g.bench_function("the time column's pass", |b| {
        b.iter(|| black_box(read(true)))
    });
    g.bench_function("reading every sample", |b| {
        b.iter(|| black_box(read(false)))
    });
    let (rec, _) = import_csv("hour.csv", &bytes, None).unwrap();
    let samples = calibrate_and_average(&rec, None).unwrap();
    let settings = TrackerSettings::default();
    g.bench_function("filtering", |b| {
        b.iter(|| {
            black_box(
                track(black_box(&samples), None, &settings)
                    .unwrap()
                    .steps
                    .len(),
            )
        })
    });
    let mut tracker = footpath::estimator::Tracker::new(&settings, 200.0).unwrap();
    let mut out = Vec::new();
    for i in 0..samples.time_s.len() {
        let (a, w) = (samples.accel_in_body_mps2[i], samples.gyro_in_body_radps[i]);
        tracker.push(samples.time_s[i], a, w, None).unwrap();
        out.extend(tracker.drain_samples());
    }
    tracker.finish();
    out.extend(tracker.drain_samples());
    let columns = TrajectoryColumns::default();
    g.bench_function("formatting the trajectory (16 columns)", |b| {
        let mut text = String::with_capacity(1 << 21);
        let mut f = Formatter::default();
        b.iter(|| {
            let mut bytes = 0;
            for s in &out {
                columns.push_row(&mut text, &mut f, s);
                if text.len() > 1 << 20 {
                    bytes += text.len();
                    text.clear();
                }
            }
            black_box(bytes + text.len())
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    bench,
    bench_simulator,
    bench_particles,
    bench_cli_stages
);
criterion_main!(benches);
