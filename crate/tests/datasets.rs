//! Accuracy and consistency on the real recordings in ../shared/data (issue 23's targets), one configuration for
//! all walks: the defaults, and for the walks the indoor preset was made for, docs/configs/indoors.json. Each
//! test prints one line per recording with its figures, stances found, mean ZUPT NIS and the share of the truth
//! inside the filter's own 95 % region, then grades them: the regression guard (today's figure plus a margin)
//! is asserted, the target is printed as met or missed. Skips with a message when ../shared/data is
//! absent. `cargo run --release -p footpath --example datasets -- [settings.json]` prints the same lines for
//! any settings file.
#![cfg(not(target_arch = "wasm32"))]
#[path = "common/recordings.rs"]
mod recordings;

use footpath::estimator::TrackerSettings;
use recordings::{quantile, Figures, Recording};
use std::path::PathBuf;

/// A configuration used for every walk, and which of each figure's regression guards applies to it.
struct Config {
    name: &'static str,
    settings: TrackerSettings,
    /// 0: the guards of the defaults; 1: those of the indoor preset.
    guard: usize,
}

/// The defaults and the indoor preset; or only the JSON file in `FOOTPATH_TEST_CONFIG` (for experiments,
/// graded against the defaults' guards).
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

/// Compare a figure with the target and with the regression guard. The guard is asserted; the target is
/// printed as met or missed, so a shortfall stays visible without blocking the rest of the pipeline.
/// docs/RESULTS.md lists both.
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

/// The consistency figures against the bands (printed, not asserted), and a guard on the NIS that
/// catches a filter gone wrong.
fn consistency(c: &str, f: &Figures, nis_guard: f64, failures: &mut Vec<String>) {
    let nis = f.zupt_mean_nis;
    let band = if (1.5..=6.0).contains(&nis) {
        "in the band"
    } else {
        "OUTSIDE THE BAND"
    };
    println!(
        "  {c}: {}: mean ZUPT NIS {nis:.2} (target 1.5-6): {band}",
        f.name
    );
    if let Some(cov) = f.coverage_95 {
        let verdict = if (0.8..=0.99).contains(&cov) {
            "target met"
        } else {
            "TARGET MISSED"
        };
        println!(
            "  {c}: {}: truth inside the filter's 95 % region {:.0} % (target 80-99 %): {verdict}",
            f.name,
            100.0 * cov
        );
        assert!((0.0..=1.0).contains(&cov));
    }
    if !(nis.is_finite() && nis <= nis_guard) {
        failures.push(format!(
            "{c}: {}: mean ZUPT NIS {nis:.2} exceeds the guard {nis_guard}",
            f.name
        ));
    }
}

/// Print every figure first, then fail with all the misses at once.
fn check(failures: Vec<String>) {
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn xio_loops_close_within_0_3_percent() {
    let Some(d) = recordings::data_dir() else {
        return;
    };
    let mut failures = Vec::new();
    let loops = ["short_walk.csv", "long_walk.csv"].map(|file| Recording::Xio { file });
    for c in configurations() {
        for f in recordings::evaluate_all(&d, &loops, &c.settings) {
            println!("{}: {}", c.name, f.line());
            // Guards: [defaults, indoors].
            let guard = if f.name.contains("short") {
                [0.35, 0.35]
            } else {
                [0.30, 0.33]
            };
            grade(
                &format!("{}: {} 3-D misclosure %", c.name, f.name),
                f.misclosure_percent.unwrap(),
                0.3,
                guard[c.guard],
                &mut failures,
            );
            consistency(c.name, &f, 40.0, &mut failures);
        }
    }
    check(failures);
}

#[test]
fn gdins_footprints_mean_error_and_final_error() {
    let Some(d) = recordings::data_dir() else {
        return;
    };
    let mut failures = Vec::new();
    let walks = [31, 32, 33].map(|n| Recording::Gdins { n });
    for c in configurations() {
        for f in recordings::evaluate_all(&d, &walks, &c.settings) {
            println!("{}: {}", c.name, f.line());
            println!(
                "{}: {}: error budget: {}",
                c.name,
                f.name,
                f.budget.as_deref().unwrap_or("")
            );
            // Guards: [defaults, indoors] for the mean (m) and the final error (%).
            let (mean_guard, final_guard) = match f.name.as_str() {
                "gdins 31" => ([0.28, 0.28], [2.0, 2.0]),
                "gdins 32" => ([0.32, 0.26], [1.2, 0.8]),
                _ => ([0.6, 0.5], [2.3, 1.05]),
            };
            grade(
                &format!("{}: {} mean per-step error m", c.name, f.name),
                f.mean_step_m.unwrap(),
                0.30,
                mean_guard[c.guard],
                &mut failures,
            );
            grade(
                &format!("{}: {} final error %", c.name, f.name),
                f.final_percent.unwrap(),
                1.5,
                final_guard[c.guard],
                &mut failures,
            );
            consistency(c.name, &f, 12.0, &mut failures);
        }
    }
    check(failures);
}

/// The gdins walks the defaults were never tuned on: running (35), fast (38) and irregular timing (40).
#[test]
fn gdins_running_fast_and_irregular_walks() {
    let Some(d) = recordings::data_dir() else {
        return;
    };
    let mut failures = Vec::new();
    let walks = [35, 38, 40].map(|n| Recording::Gdins { n });
    // (guard on the mean per-step error m, on the final error %, on the mean ZUPT NIS): today's plus a margin.
    let guards = [(1.1, 3.5, 50.0), (2.0, 6.0, 6.0), (3.8, 8.5, 3.0)];
    for (f, (mean_guard, final_guard, nis_guard)) in
        recordings::evaluate_all(&d, &walks, &TrackerSettings::default())
            .iter()
            .zip(guards)
    {
        println!("defaults: {}", f.line());
        println!(
            "defaults: {}: {} stances found for {} footprints; error budget: {}",
            f.name,
            f.steps + 1,
            f.footprints.unwrap(),
            f.budget.as_deref().unwrap_or("")
        );
        grade(
            &format!("defaults: {} mean per-step error m", f.name),
            f.mean_step_m.unwrap(),
            0.30,
            mean_guard,
            &mut failures,
        );
        grade(
            &format!("defaults: {} final error %", f.name),
            f.final_percent.unwrap(),
            1.5,
            final_guard,
            &mut failures,
        );
        consistency("defaults", f, nis_guard, &mut failures);
        // Missing one stance in a run costs metres (issue 23 item 1): one stance for every footprint.
        let footprints = f.footprints.unwrap();
        if f.steps + 1 < footprints {
            failures.push(format!(
                "{}: {} stances found for {footprints} footprints",
                f.name,
                f.steps + 1
            ));
        }
    }
    check(failures);
}

#[test]
fn gaitmap_stride_length_error_per_foot() {
    let Some(d) = recordings::data_dir() else {
        return;
    };
    let mut failures = Vec::new();
    let feet = ["left", "right"].map(|foot| Recording::Gaitmap { foot });
    for c in configurations() {
        for f in recordings::evaluate_all(&d, &feet, &c.settings) {
            println!("{}: {}", c.name, f.line());
            grade(
                &format!("{}: {} stride-length MAE m", c.name, f.name),
                f.stride_mae_m.unwrap(),
                0.04,
                0.045,
                &mut failures,
            );
            consistency(c.name, &f, 120.0, &mut failures);
        }
    }
    check(failures);
}

/// The 27 pyshoe-vicon trials with the defaults: pyshoe's ARMSE against Vicon at every sample (median, 90th
/// percentile, worst, against pyshoe's own detector tuned trial by trial), by activity, and the height error on
/// the two stairs trials.
#[test]
fn pyshoe_vicon_trials_armse_and_stairs_height() {
    let Some(d) = recordings::data_dir() else {
        return;
    };
    let mut failures = Vec::new();
    let trials = recordings::pyshoe_trials(&d);
    let figures = recordings::evaluate_all(&d, &trials, &TrackerSettings::default());
    for f in &figures {
        println!("defaults: {}", f.line());
        consistency("defaults", f, 250.0, &mut failures);
    }
    let armse: Vec<f64> = figures.iter().filter_map(|f| f.armse_m).collect();
    assert_eq!(armse.len(), 27, "every trial graded");
    let tuned: Vec<f64> = figures
        .iter()
        .filter_map(|f| f.tuned_shoe_armse_m)
        .collect();
    println!(
        "defaults: pyshoe-vicon ARMSE: median {:.3} m, 90th pct {:.3} m, worst {:.3} m; pyshoe's SHOE tuned per trial: \
         median {:.3} m, 90th pct {:.3} m",
        quantile(&armse, 0.5),
        quantile(&armse, 0.9),
        quantile(&armse, 1.0),
        quantile(&tuned, 0.5),
        quantile(&tuned, 0.9)
    );
    let mut kinds: Vec<String> = figures.iter().map(|f| f.kind.clone()).collect();
    kinds.sort_unstable();
    kinds.dedup();
    for kind in kinds {
        let k: Vec<f64> = figures
            .iter()
            .filter(|f| f.kind == kind)
            .filter_map(|f| f.armse_m)
            .collect();
        println!(
            "defaults: pyshoe-vicon {kind}: median ARMSE {:.3} m over {} trials",
            quantile(&k, 0.5),
            k.len()
        );
    }
    grade(
        "defaults: pyshoe-vicon median ARMSE m",
        quantile(&armse, 0.5),
        0.045,
        0.09,
        &mut failures,
    );
    grade(
        "defaults: pyshoe-vicon 90th pct ARMSE m",
        quantile(&armse, 0.9),
        0.12,
        0.17,
        &mut failures,
    );
    grade(
        "defaults: pyshoe-vicon worst ARMSE m",
        quantile(&armse, 1.0),
        0.25,
        0.25,
        &mut failures,
    );
    for (trial, guard) in [("2018-02-09-11-18-04", 0.25), ("2018-02-09-11-22-01", 0.2)] {
        let f = figures.iter().find(|f| f.name.ends_with(trial)).unwrap();
        grade(
            &format!("defaults: pyshoe-vicon stairs {trial} height RMS error m"),
            f.height_rms_m.unwrap(),
            0.08,
            guard,
            &mut failures,
        );
    }
    check(failures);
}

/// The gyro's saturation repair was designed on gdins walk 35 (its clipped plateaus set the run and plateau
/// rules); this grades it on recordings it was not designed on: the pyshoe-vicon trials with running, whose
/// gyro clips at ±9.1 rad/s. Held out, the repair must lower their median ARMSE, and change the walking
/// trials by little.
#[test]
fn gyro_repair_fitted_on_gdins_35_helps_the_held_out_pyshoe_running_trials() {
    let Some(d) = recordings::data_dir() else {
        return;
    };
    let trials = recordings::pyshoe_trials(&d);
    let mut off = TrackerSettings::default();
    off.ekf.gyro_desaturate = false;
    let (with, without) = (
        recordings::evaluate_all(&d, &trials, &TrackerSettings::default()),
        recordings::evaluate_all(&d, &trials, &off),
    );
    let median = |figures: &[Figures], running: bool| {
        let v: Vec<f64> = figures
            .iter()
            .filter(|f| f.kind.contains("running") == running)
            .filter_map(|f| f.armse_m)
            .collect();
        quantile(&v, 0.5)
    };
    for running in [true, false] {
        println!(
            "pyshoe-vicon {} trials, median ARMSE: repair on {:.3} m, off {:.3} m",
            if running { "running" } else { "other" },
            median(&with, running),
            median(&without, running)
        );
    }
    assert!(median(&with, true) < median(&without, true));
    assert!(median(&with, false) <= median(&without, false) + 0.01);
}

/// Filling in a missed stance (`stance.adaptive_fill_after_s`, `stance.adaptive_fill_depth_decades`) was fitted
/// on the 27 pyshoe-vicon trials alone; graded here on the recordings it was not fitted on. It must lower gdins
/// 35's (running) error, cost the other gdins walks at most 2 cm, and leave the x-io loops and gaitmap's strides,
/// whose stances the threshold finds, exactly as they are.
#[test]
fn filling_missed_stances_fitted_on_pyshoe_holds_on_the_held_out_walks() {
    let Some(d) = recordings::data_dir() else {
        return;
    };
    let mut walks: Vec<Recording> = [31, 32, 33, 35, 38, 40]
        .map(|n| Recording::Gdins { n })
        .into();
    walks.extend(["short_walk.csv", "long_walk.csv"].map(|file| Recording::Xio { file }));
    walks.extend(["left", "right"].map(|foot| Recording::Gaitmap { foot }));
    let mut off = TrackerSettings::default();
    off.stance.adaptive_fill_after_s = 0.0;
    let with = recordings::evaluate_all(&d, &walks, &TrackerSettings::default());
    let without = recordings::evaluate_all(&d, &walks, &off);
    for (a, b) in with.iter().zip(&without) {
        println!("filling on:  {}", a.line());
        println!("filling off: {}", b.line());
        match (a.mean_step_m, b.mean_step_m) {
            (Some(on), Some(off)) if a.name == "gdins 35" => {
                assert!(on < 0.8 * off, "{}: {on} m filled, {off} m not", a.name)
            }
            (Some(on), Some(off)) => assert!(on <= off + 0.02, "{}: {on} m vs {off} m", a.name),
            _ => {
                assert_eq!(a.misclosure_percent, b.misclosure_percent, "{}", a.name);
                assert_eq!(a.stride_mae_m, b.stride_mae_m, "{}", a.name);
                assert_eq!(a.steps, b.steps, "{}", a.name);
            }
        }
    }
}

/// A footstep right after a stance that began moving sets a floor only if the foot stood
/// (`ekf.level_floor_min_depth_decades`). The depth was read off stairs 2018-02-09-11-18-04 (standing stances
/// 2.5–3 decades under the threshold, a foot moved through a stair at most 0.7); graded here on the other
/// stairs trial, whose height must improve by a third, and on every other recording, which must keep its
/// figures (no footstep there follows a held stance and fails the depth).
#[test]
fn a_floor_only_where_the_foot_stood_fitted_on_one_stair_trial_holds_on_the_rest() {
    let Some(d) = recordings::data_dir() else {
        return;
    };
    let trials = recordings::all(&d);
    let mut any = TrackerSettings::default();
    any.ekf.level_floor_min_depth_decades = 0.0;
    let with = recordings::evaluate_all(&d, &trials, &TrackerSettings::default());
    let without = recordings::evaluate_all(&d, &trials, &any);
    for (on, off) in with.iter().zip(&without) {
        println!("standing floors: {}", on.line());
        if on.name.ends_with("2018-02-09-11-18-04") {
            println!("any floor:       {}", off.line());
            continue;
        }
        if on.name.ends_with("2018-02-09-11-22-01") {
            println!("any floor:       {}", off.line());
            let (h_on, h_off) = (on.height_rms_m.unwrap(), off.height_rms_m.unwrap());
            assert!(
                h_on < h_off * 2.0 / 3.0,
                "{}: height {h_on} m vs {h_off} m",
                on.name
            );
            continue;
        }
        assert_eq!(on.line(), off.line(), "held out, unchanged");
    }
}

/// The accelerometer's motion error (`ekf.accel_motion_error_std`, on the horizontal channels) was fitted on the
/// 12 pyshoe-vicon walking trials alone; graded here on everything else. Held out, it must lower the other pyshoe
/// trials' median and worst ARMSE, keep the stairs' height, cost no gdins walk more than 2 cm, and keep the x-io
/// loops and gaitmap's strides within their targets.
#[test]
fn motion_error_fitted_on_pyshoe_walking_holds_on_the_held_out_recordings() {
    let Some(d) = recordings::data_dir() else {
        return;
    };
    let trials: Vec<Recording> = recordings::all(&d);
    let mut off = TrackerSettings::default();
    off.ekf.accel_motion_error_std = 0.0;
    let with = recordings::evaluate_all(&d, &trials, &TrackerSettings::default());
    let without = recordings::evaluate_all(&d, &trials, &off);
    let held_out = |f: &Figures| !(f.name.starts_with("pyshoe") && f.kind == "walking");
    let armse = |figures: &[Figures]| -> Vec<f64> {
        figures
            .iter()
            .filter(|f| held_out(f))
            .filter_map(|f| f.armse_m)
            .collect()
    };
    let (a, b) = (armse(&with), armse(&without));
    println!(
        "held-out pyshoe ({} trials): median ARMSE {:.3} m (off {:.3}), worst {:.3} m (off {:.3})",
        a.len(),
        quantile(&a, 0.5),
        quantile(&b, 0.5),
        quantile(&a, 1.0),
        quantile(&b, 1.0)
    );
    assert!(quantile(&a, 0.5) <= quantile(&b, 0.5));
    assert!(quantile(&a, 1.0) < quantile(&b, 1.0));
    for (on, off) in with.iter().zip(&without).filter(|(f, _)| held_out(f)) {
        println!("motion error on:  {}", on.line());
        println!("motion error off: {}", off.line());
        if on.kind == "stairs" {
            let (h_on, h_off) = (on.height_rms_m.unwrap(), off.height_rms_m.unwrap());
            assert!(
                h_on <= h_off + 0.01,
                "{}: height {h_on} m vs {h_off} m",
                on.name
            );
        }
        if let (Some(x), Some(y)) = (on.mean_step_m, off.mean_step_m) {
            assert!(x <= y + 0.02, "{}: {x} m vs {y} m", on.name);
        }
        if let Some(m) = on.misclosure_percent {
            assert!(m <= 0.3, "{}: misclosure {m} %", on.name);
        }
        if let Some(m) = on.stride_mae_m {
            assert!(m <= 0.04, "{}: stride MAE {m} m", on.name);
        }
    }
}

#[test]
fn the_reported_covariance_fitted_on_pyshoe_walking_covers_the_held_out_walks() {
    // `ekf.consider_gyro_bias_std_dps` (0.3 deg/s) was picked on the pyshoe-vicon walking trials alone, as the
    // grid value whose median coverage is nearest 95 %; graded here on the other pyshoe trials (running, stairs,
    // crawling, mixed) and on gdins. The gain, and so every estimate, is the same with it or without it.
    let Some(d) = recordings::data_dir() else {
        return;
    };
    let trials = recordings::all(&d);
    let mut gain_only = TrackerSettings::default();
    gain_only.ekf.consider_gyro_bias_std_dps = 0.0;
    gain_only.ekf.consider_stride_scale_std = 0.0;
    let (with, without) = (
        recordings::evaluate_all(&d, &trials, &TrackerSettings::default()),
        recordings::evaluate_all(&d, &trials, &gain_only),
    );
    let fit = |f: &Figures| f.name.starts_with("pyshoe") && f.kind == "walking";
    let held_out_pyshoe = |f: &Figures| f.name.starts_with("pyshoe") && f.kind != "walking";
    let gdins = |f: &Figures| f.name.starts_with("gdins");
    for (what, pick) in [
        (
            "fitted on: pyshoe walking",
            &fit as &dyn Fn(&Figures) -> bool,
        ),
        (
            "held out: pyshoe running, stairs, crawling",
            &held_out_pyshoe,
        ),
        ("held out: gdins", &gdins),
    ] {
        let ((a, n), (b, _)) = (
            median_coverage(&with, pick),
            median_coverage(&without, pick),
        );
        println!(
            "{what} ({n}): median share of the truth inside the 95 % region {:.0} % (gain's covariance {:.0} %)",
            100.0 * a,
            100.0 * b
        );
    }
    for (a, b) in with.iter().zip(&without) {
        // Every figure but the coverage is the same: only the reported covariance changed.
        assert_same_estimates(a, b);
        if let (Some(x), Some(y)) = (a.coverage_95, b.coverage_95) {
            assert!(x >= y, "{}: coverage {x} < {y}", a.name);
        }
    }
    let (held, _) = median_coverage(&with, &held_out_pyshoe);
    assert!(
        (0.8..=0.99).contains(&held),
        "held-out pyshoe median coverage {held}"
    );
    assert!(median_coverage(&with, &gdins).0 > median_coverage(&without, &gdins).0);
}

#[test]
fn the_stride_scale_measured_on_pyshoe_walking_covers_the_held_out_walks() {
    // `ekf.consider_stride_scale_std` is the RMS over the pyshoe-vicon walking trials of our stride length over
    // Vicon's, less 1 (each trial's median ratio): a measurement, not a fit to coverage. Graded on gdins, whose
    // long walks are where a scale error shows. It changes the reported covariance alone.
    let Some(d) = recordings::data_dir() else {
        return;
    };
    let trials = recordings::all(&d);
    let mut off = TrackerSettings::default();
    off.ekf.consider_stride_scale_std = 0.0;
    let (with, without) = (
        recordings::evaluate_all(&d, &trials, &TrackerSettings::default()),
        recordings::evaluate_all(&d, &trials, &off),
    );
    let ratios: Vec<f64> = without
        .iter()
        .filter(|f| f.name.starts_with("pyshoe") && f.kind == "walking")
        .filter_map(|f| f.stride_ratio)
        .collect();
    let measured =
        (ratios.iter().map(|r| (r - 1.0).powi(2)).sum::<f64>() / ratios.len() as f64).sqrt();
    let set = TrackerSettings::default().ekf.consider_stride_scale_std;
    println!(
        "stride scale: RMS of (ours / Vicon - 1) over {} pyshoe walking trials {measured:.4}; the setting {set}",
        ratios.len()
    );
    assert!(
        ratios.len() >= 10 && (measured - set).abs() < 0.005,
        "{measured} vs {set}"
    );
    let gdins = |f: &Figures| f.name.starts_with("gdins");
    let pyshoe = |f: &Figures| f.name.starts_with("pyshoe");
    for (a, b) in with.iter().zip(&without) {
        println!(
            "{:<32} coverage {:?} -> {:?}",
            a.name,
            b.coverage_95.map(|c| (100.0 * c).round()),
            a.coverage_95.map(|c| (100.0 * c).round())
        );
        // Every estimate is the same: only the reported covariance changed.
        assert_same_estimates(a, b);
        if let (Some(x), Some(y)) = (a.coverage_95, b.coverage_95) {
            assert!(x >= y, "{}: coverage {x} < {y}", a.name);
        }
    }
    let walking = |f: &Figures| pyshoe(f) && f.kind == "walking";
    let other = |f: &Figures| pyshoe(f) && f.kind != "walking";
    for (what, pick) in [
        (
            "measured on: pyshoe walking",
            &walking as &dyn Fn(&Figures) -> bool,
        ),
        ("held out: other pyshoe", &other),
    ] {
        println!(
            "{what}: median coverage {:.2} -> {:.2}",
            median_coverage(&without, pick).0,
            median_coverage(&with, pick).0
        );
    }
    let (g_with, g_without) = (
        median_coverage(&with, &gdins).0,
        median_coverage(&without, &gdins).0,
    );
    println!("held out: gdins median coverage {g_without:.2} -> {g_with:.2}");
    assert!(g_with >= g_without + 0.15, "gdins {g_without} -> {g_with}");
    // The short pyshoe trials barely move, and stay under 99 % at the median.
    assert!(median_coverage(&with, &pyshoe).0 <= 0.99);
}

/// The median share of the truth inside the 95 % region over the recordings `pick` keeps, and their count.
fn median_coverage(figures: &[Figures], pick: &dyn Fn(&Figures) -> bool) -> (f64, usize) {
    let v: Vec<f64> = figures
        .iter()
        .filter(|f| pick(f))
        .filter_map(|f| f.coverage_95)
        .collect();
    (quantile(&v, 0.5), v.len())
}

/// The two runs of one recording estimated the same: every figure but the coverage, and the NIS.
fn assert_same_estimates(a: &Figures, b: &Figures) {
    assert_eq!(
        (
            a.mean_step_m,
            a.armse_m,
            a.misclosure_percent,
            a.stride_mae_m,
            a.steps
        ),
        (
            b.mean_step_m,
            b.armse_m,
            b.misclosure_percent,
            b.stride_mae_m,
            b.steps
        ),
        "{}",
        a.name
    );
    assert_eq!(a.zupt_mean_nis, b.zupt_mean_nis, "{}", a.name);
}
