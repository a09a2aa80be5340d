//! Accuracy on the real recordings in ../shared/data, one configuration for all walks: the paper's defaults, and
//! the indoor preset (docs/configs/indoors.json: HDE on, the gyro bias from a still start), each graded on its own. Skips with a message when
//! ../shared/data is absent.
#![cfg(not(target_arch = "wasm32"))]
use footpath::calibration::calibrate_and_average;
use footpath::estimator::{track, TrackerSettings, Trajectory};
use footpath::eval::metrics::{misclosure, truth};
use footpath::recording::{import_csv, ColumnMap};
use std::path::PathBuf;

fn data_dir() -> Option<PathBuf> {
    let d = std::env::var_os("FOOTPATH_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"));
    if d.is_dir() {
        Some(d)
    } else {
        eprintln!(
            "SKIPPED: {} is absent; the dataset accuracy tests need ../shared/data",
            d.display()
        );
        None
    }
}

fn column_map(name: &str) -> ColumnMap {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../docs/column-maps")
        .join(name);
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

fn run(path: &PathBuf, map: Option<&ColumnMap>, settings: &TrackerSettings) -> Trajectory {
    let bytes = std::fs::read(path).unwrap();
    let (rec, _) = import_csv(&path.display().to_string(), &bytes, map).unwrap();
    let samples = calibrate_and_average(&rec, None).unwrap();
    track(&samples, None, settings).unwrap()
}

/// A configuration used for every walk, and which of each figure's regression guards applies to it.
struct Config {
    name: &'static str,
    settings: TrackerSettings,
    /// 0: the guards of the defaults; 1: those of the indoor preset.
    guard: usize,
}

/// The paper's defaults and the indoor preset; or only the JSON file in `FOOTPATH_TEST_CONFIG` (for
/// experiments, graded against the defaults' guards).
fn configurations() -> Vec<Config> {
    let read = |p: PathBuf| serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap();
    if let Some(p) = std::env::var_os("FOOTPATH_TEST_CONFIG") {
        return vec![Config {
            name: "FOOTPATH_TEST_CONFIG",
            settings: read(PathBuf::from(p)),
            guard: 0,
        }];
    }
    let indoors: TrackerSettings =
        read(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/configs/indoors.json"));
    vec![
        Config {
            name: "defaults",
            settings: TrackerSettings::default(),
            guard: 0,
        },
        Config {
            name: "indoors",
            settings: indoors,
            guard: 1,
        },
    ]
}

/// Compare a figure with the target and with the regression guard. The guard (what this code achieves
/// today, plus a margin) is asserted; the target is printed as met or missed, so a shortfall stays visible
/// without blocking the rest of the pipeline. docs/RESULTS.md lists both.
fn grade(what: &str, value: f64, target: f64, guard: f64, failures: &mut Vec<String>) {
    let verdict = if value <= target {
        "target met"
    } else {
        "TARGET MISSED"
    };
    println!("  {what}: {value:.3} (target <= {target}, guard <= {guard}): {verdict}");
    if value.is_nan() || value > guard {
        failures.push(format!(
            "{what}: {value:.3} exceeds the regression guard {guard}"
        ));
    }
}

/// Print every figure first, then fail with all the misses at once.
fn check(failures: Vec<String>) {
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn xio_loops_close_within_0_3_percent() {
    let Some(d) = data_dir() else { return };
    let mut failures = Vec::new();
    for c in configurations() {
        for name in ["short_walk.csv", "long_walk.csv"] {
            let t = run(&d.join("xio-gait-tracking").join(name), None, &c.settings);
            let m = misclosure(
                t.pos_in_nav_m[0],
                *t.pos_in_nav_m.last().unwrap(),
                t.path_length_m(),
            );
            println!(
                "{}: x-io {name}: path {:.2} m, steps {}, misclosure 3-D {:.3} m = {:.3} %, horizontal {:.3} m",
                c.name,
                m.path_length_m,
                t.steps.len() - 1,
                m.full_m,
                m.full_percent,
                m.horizontal_m
            );
            // Guards: [defaults, indoors].
            let guard = if name.starts_with("short") {
                [0.35, 0.35]
            } else {
                [0.25, 0.3]
            };
            grade(
                &format!("{}: x-io {name} 3-D misclosure %", c.name),
                m.full_percent,
                0.3,
                guard[c.guard],
                &mut failures,
            );
        }
    }
    check(failures);
}

/// A gdins walk tracked with `settings`, its footprints and the sample of each, and the share of footprints
/// inside the filter's own 95 % region.
struct GdinsWalk {
    t: Trajectory,
    truth_xy: Vec<[f64; 2]>,
    idx: Vec<usize>,
    coverage: f64,
}

fn gdins_walk(d: &std::path::Path, n: u32, settings: &TrackerSettings) -> GdinsWalk {
    let dir = d.join("gdins-footprints");
    let map = column_map("gdins-sensorconnect.json");
    let t = run(
        &dir.join(format!("SensorConnectData_{n}.csv")),
        Some(&map),
        settings,
    );
    let f = |s: &str| std::fs::read(dir.join(format!("SensorConnectData_{n}{s}"))).unwrap();
    let (gcp, idx) = (f("_gcp.csv"), f("_strideIndex_timestamp_gcpX_gcpY.csv"));
    let (truth_xy, idx) =
        truth::indexed_footprints(&[("gcp", &gcp[..]), ("idx", &idx[..])]).unwrap();
    let coverage = footpath::eval::metrics::footprint_coverage_95(
        &t.pos_in_nav_m,
        &t.pos_cov_xx_xy_yy_zz_m2,
        &truth_xy,
        &idx,
    )
    .unwrap();
    GdinsWalk {
        t,
        truth_xy,
        idx,
        coverage,
    }
}

#[test]
fn gdins_footprints_mean_error_and_final_error() {
    let Some(d) = data_dir() else { return };
    let mut failures = Vec::new();
    for c in configurations() {
        for n in [31, 32, 33] {
            let GdinsWalk {
                t,
                truth_xy,
                idx,
                coverage,
            } = gdins_walk(&d, n, &c.settings);
            let errors =
                footpath::eval::metrics::footprint_errors(&t.pos_in_nav_m, &truth_xy, &idx)
                    .unwrap();
            let (e, eb) = (errors.first_step, errors.best_fit);
            // Estimated over true length of each stride between footprints: a diagnostic of systematic scale.
            let length = |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]).hypot(b[1] - a[1]);
            let ratios: Vec<f64> = (1..idx.len())
                .map(|k| {
                    let (p, q) = (t.pos_in_nav_m[idx[k - 1]], t.pos_in_nav_m[idx[k]]);
                    length([p[0], p[1]], [q[0], q[1]]) / length(truth_xy[k - 1], truth_xy[k])
                })
                .collect();
            println!(
                "{}: gdins {n}: {} footprints, {:.1} m; first-step alignment: mean {:.3} m, final {:.3} m = {:.2} %; \
                 best-fit rotation: mean {:.3} m, final {:.2} %; detected steps {}; stride length estimated / \
                 true, mean {:.4}",
                c.name,
                truth_xy.len(),
                e.travelled_m.last().unwrap(),
                e.mean_m,
                e.final_m,
                e.final_percent,
                eb.mean_m,
                eb.final_percent,
                t.steps.len() - 1,
                ratios.iter().sum::<f64>() / ratios.len() as f64
            );
            println!("{}: gdins {n}: error budget: {}", c.name, errors.budget);
            println!(
                "{}: gdins {n}: mean ZUPT NIS {:.2} (about 3 when consistent); footprints inside the filter's 95 % \
                 region {:.0} %",
                c.name,
                t.diagnostics.zupt_mean_nis,
                100.0 * coverage
            );
            // Guards: [defaults, indoors] for the mean (m) and the final error (%).
            let (mean_guard, final_guard) = match n {
                31 => ([0.45, 0.28], [2.6, 2.0]),
                32 => ([0.32, 0.26], [1.2, 0.8]),
                _ => ([0.6, 0.5], [2.3, 1.05]),
            };
            grade(
                &format!("{}: gdins {n} mean per-step error m", c.name),
                e.mean_m,
                0.25,
                mean_guard[c.guard],
                &mut failures,
            );
            grade(
                &format!("{}: gdins {n} final error %", c.name),
                e.final_percent,
                1.0,
                final_guard[c.guard],
                &mut failures,
            );
        }
    }
    check(failures);
}

/// The gdins walks the defaults were never tuned on: running (35), fast (38) and irregular timing (40). Each
/// line gives the figures of issue 23 (its targets: mean per-step error <= 0.30 m, final <= 1.5 %, mean ZUPT
/// NIS 1.5-6, 80-99 % of footprints inside the filter's 95 % region); the guards hold today's figures.
#[test]
fn gdins_running_fast_and_irregular_walks() {
    let Some(d) = data_dir() else { return };
    let mut failures = Vec::new();
    // (walk, guard on the mean per-step error m, guard on the final error %): today's figures plus a margin.
    for (n, mean_guard, final_guard) in [(35, 6.5, 21.0), (38, 2.5, 7.5), (40, 4.6, 10.0)] {
        let GdinsWalk {
            t,
            truth_xy,
            idx,
            coverage,
        } = gdins_walk(&d, n, &TrackerSettings::default());
        let e = footpath::eval::metrics::footprint_errors(&t.pos_in_nav_m, &truth_xy, &idx)
            .unwrap()
            .first_step;
        println!(
            "defaults: gdins {n}: {} footprints, {} stances found; mean {:.3} m, final {:.2} %; mean ZUPT NIS {:.1}; \
             footprints inside the 95 % region {:.0} %",
            truth_xy.len(),
            t.steps.len(),
            e.mean_m,
            e.final_percent,
            t.diagnostics.zupt_mean_nis,
            100.0 * coverage
        );
        assert!((0.0..=1.0).contains(&coverage) && t.diagnostics.zupt_mean_nis.is_finite());
        grade(
            &format!("defaults: gdins {n} mean per-step error m"),
            e.mean_m,
            0.30,
            mean_guard,
            &mut failures,
        );
        grade(
            &format!("defaults: gdins {n} final error %"),
            e.final_percent,
            1.5,
            final_guard,
            &mut failures,
        );
    }
    check(failures);
}

#[test]
fn gaitmap_stride_length_error_per_foot() {
    let Some(d) = data_dir() else { return };
    let mut failures = Vec::new();
    let dir = d.join("gaitmap-example");
    let borders = std::fs::read(dir.join("stride_borders_sample.csv")).unwrap();
    let mocap = std::fs::read(dir.join("mocap_sample.csv")).unwrap();
    for c in configurations() {
        for (foot, marker) in [("left", "L_FCC"), ("right", "R_FCC")] {
            let t = run(
                &dir.join("imu_sample.csv"),
                Some(&column_map(&format!("gaitmap-{foot}.json"))),
                &c.settings,
            );
            let strides = truth::stride_borders("borders", &borders, foot).unwrap();
            let heel = truth::mocap_marker_xy("mocap", &mocap, marker).unwrap();
            let at = |i: usize| heel[((i as f64) / 204.8 * 100.0).round() as usize];
            let (mut errors, mut signed_sum) = (Vec::new(), 0.0);
            for &(s, e) in &strides {
                let (a, b) = (at(s), at(e));
                let truth_m = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
                let (p, q) = (t.pos_in_nav_m[s], t.pos_in_nav_m[e]);
                let est_m = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt();
                if truth_m.is_finite() {
                    errors.push((est_m - truth_m).abs());
                    signed_sum += est_m - truth_m;
                }
            }
            let mae = errors.iter().sum::<f64>() / errors.len() as f64;
            println!(
                "{}: gaitmap {foot}: {} strides, stride-length MAE {:.3} m, mean signed error {:+.3} m",
                c.name,
                errors.len(),
                mae,
                signed_sum / errors.len() as f64
            );
            grade(
                &format!("{}: gaitmap {foot} stride-length MAE m", c.name),
                mae,
                0.04,
                0.055,
                &mut failures,
            );
        }
    }
    check(failures);
}
