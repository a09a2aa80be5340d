//! `footpath track`: the IMU, IMU/US or IUP system on a recording; prints the summary, writes the outputs.
use crate::args::TrackArgs;
use crate::inputs::*;
use footpath::calibration::{calibrate_and_average, ImuSamples};
use footpath::estimator::{track_aided, BatchOptions, Diagnostics, TrackerSettings, Trajectory};
use footpath::eval::metrics;
use footpath::recording::Recording;
use footpath::systems::imu_us::UltrasoundSettings;
use footpath::Error;
use std::io::Write;
use std::path::{Path, PathBuf};

pub fn run(args: TrackArgs) -> Result<(), Error> {
    let settings = load_settings(&args.config, &args.set)?;
    if args.jobs == Some(0) {
        return Err(flag_error("--jobs", "must be at least 1"));
    }
    if args.json && args.out.as_deref().is_some_and(is_stream) {
        return Err(flag_error(
            "--json",
            "the trajectory goes to standard output (--out): write it to a file, or leave out --json",
        ));
    }
    if super::track_batch::is_batch(&args) && args.input.gyro.is_some() {
        return Err(flag_error(
            "--gyro",
            "is for one recording whose accelerometer and gyroscope are in two files, not a batch",
        ));
    }
    if !super::track_batch::is_batch(&args) && args.out_format != "csv" {
        return Err(flag_error(
            "--out-format",
            "is for a batch's --out-dir; for one recording, name the output FILE.arrow",
        ));
    }
    if super::track_batch::is_batch(&args) {
        return super::track_batch::run(&args, &settings);
    }
    let mode = args.mode.as_str();
    if mode != "iup" && (args.iup_steps.is_some() || args.particles_out.is_some()) {
        return Err(flag_error(
            if args.iup_steps.is_some() {
                "--iup-steps"
            } else {
                "--particles-out"
            },
            "needs --mode iup",
        ));
    }
    // The IMU system alone streams; ultrasound, the floor plan and footprints work on the whole walk.
    if mode == "imu" && args.footprints.is_none() && args.input.gyro.is_none() {
        return super::track_stream::run(&args, &settings);
    }
    if args.columns_out.is_some() {
        return Err(flag_error(
            "--columns-out",
            "is for --mode imu without --footprints (the streaming run)",
        ));
    }
    let us_settings: UltrasoundSettings = load_json(&args.us_config, "ultrasound settings")?;
    let (rec, calibration, report) = load_input(&args.input)?;
    let samples = calibrate_and_average(&rec, calibration.as_ref())?;
    let wants_us = mode == "imu-us" || (mode == "iup" && args.iup_input == "imu-us");
    if wants_us && rec.ultrasound.is_empty() {
        return Err(file_error(
            &args.input.file,
            format!(
                "--mode {mode} with ultrasound needs ultrasound frames, and the recording has none"
            ),
        ));
    }
    let log_updates = args.diagnostics.is_some();
    // The systems' own lines: on standard output beside the summary, on standard error under --json.
    let mut info: Box<dyn Write> = if args.json {
        Box::new(std::io::stderr())
    } else {
        Box::new(std::io::stdout())
    };
    let mut t = if wants_us && args.us_method == "ekf" {
        track_with_ranges(
            &samples,
            &rec,
            &settings,
            &us_settings,
            log_updates,
            &mut *info,
        )?
    } else {
        let options = BatchOptions {
            log_updates,
            ..Default::default()
        };
        track_aided(
            &samples,
            rec.proximity.as_ref(),
            options,
            &settings,
            &mut |_, _| {},
        )?
    };
    // The IMU tracker's updates, before IMU/US or IUP move the steps.
    write(&args.diagnostics, || footpath::export::updates_csv(&t))?;
    let iup = if mode == "iup" {
        Some(load_iup_inputs(
            &args.map,
            args.svg_scale,
            &args.start,
            &args.pf_config,
        )?)
    } else {
        None
    };
    if wants_us && args.us_method == "fusion" {
        t = fuse_ultrasound(&t, &rec, &us_settings, &mut *info)?;
    }
    if let Some(inputs) = iup {
        t = constrain_to_plan(&t, inputs, &args, &mut *info)?;
    }
    print_whole_walk_summary(&args, &settings, &rec, &t, &report);
    if let (Some(fp), Some(fs)) = (&args.footprints, &args.footprint_samples) {
        print_footprint_errors(&t, fp, fs)?;
    }
    write_trajectory(&args.out, &t)?;
    write(&args.steps, || footpath::export::steps_csv(&t))
}

/// The summary of a walk tracked whole (text, or JSON under `--json`), and the warning when no person walks it.
fn print_whole_walk_summary(
    args: &TrackArgs,
    settings: &TrackerSettings,
    rec: &Recording,
    t: &Trajectory,
    report: &footpath::recording::ImportReport,
) {
    let summary = Summary {
        samples: rec.len(),
        duration_s: rec.duration_s(),
        median_dt_s: rec.median_dt_s(),
        step_count: t.step_count(),
        path_m: t.path_length_m(),
        first_m: t.pos_in_nav_m.first().copied(),
        last_m: t.pos_in_nav_m.last().copied().unwrap_or_default(),
        diagnostics: t.diagnostics.clone(),
    };
    let mut implausible = footpath::estimator::trajectory::implausible_result(
        summary.path_m,
        summary.step_count,
        summary.duration_s,
        t.loop_misclosure().full_m,
    );
    implausible.extend(summary.diagnostics.warnings());
    for w in &implausible {
        warn(w);
    }
    if args.json {
        let mut warnings = report.warnings.clone();
        warnings.extend(implausible);
        print_summary_json(&summary, &args.input.file, &report.notes, &warnings);
    } else {
        print_summary(&summary, settings, &args.input.file, &mut std::io::stdout());
    }
}

/// The IMU/US system's "ekf" method: the inter-foot ranges as EKF updates inside the tracker.
fn track_with_ranges(
    samples: &ImuSamples,
    rec: &Recording,
    settings: &TrackerSettings,
    us_settings: &UltrasoundSettings,
    log_updates: bool,
    to: &mut dyn Write,
) -> Result<Trajectory, Error> {
    let t = footpath::systems::imu_us::track_with_range_updates(
        samples,
        rec.proximity.as_ref(),
        &rec.ultrasound,
        settings,
        us_settings,
        log_updates,
    )?;
    let d = t.diagnostics.range_aiding.clone().unwrap_or_default();
    let _ = writeln!(
        to,
        "ultrasound    {} range updates in the EKF ({} rejected by the NIS gate), mean NIS {:.2}, \
         RMS innovation {:.4} m; {} right-foot fixes",
        d.updates, d.rejected, d.mean_nis, d.mean_rms_innovation_m, d.anchors
    );
    Ok(t)
}

/// The IMU/US system's "fusion" method (§2.5): steps from two fixes, fused with the IMU steps.
fn fuse_ultrasound(
    t: &Trajectory,
    rec: &Recording,
    us_settings: &UltrasoundSettings,
    to: &mut dyn Write,
) -> Result<Trajectory, Error> {
    let (corrected, us) =
        footpath::systems::imu_us::apply_ultrasound(t, &rec.ultrasound, us_settings)?;
    let used = us.iter().filter(|s| s.used).count();
    let _ = writeln!(
        to,
        "ultrasound    {used} of {} steps corrected; the others use the IMU alone",
        us.len()
    );
    for s in us.iter().filter(|s| !s.used) {
        let _ = writeln!(
            to,
            "              step {}: {}",
            s.step,
            s.reason.as_deref().unwrap_or("-")
        );
    }
    Ok(corrected)
}

/// The IUP system (§2.6): the steps through the particle filter on the floor plan; writes its own outputs.
fn constrain_to_plan(
    t: &Trajectory,
    (plan, start, ps): IupInputs,
    args: &TrackArgs,
    to: &mut dyn Write,
) -> Result<Trajectory, Error> {
    let run = footpath::systems::iup::run::run_iup(
        t,
        &plan,
        &start,
        &ps,
        args.seed,
        args.particles_out.is_some(),
    )?;
    write(&args.iup_steps, || footpath::export::iup_steps_csv(&run))?;
    write(&args.particles_out, || {
        footpath::export::particles_csv(&run)
    })?;
    let u = run.summary();
    let _ = writeln!(
        to,
        "particles     {} on {} walls; mean cloud spread {:.3} m; {} steps fully blocked, \
         {} estimates kept out of a wall",
        ps.particles,
        plan.walls.len(),
        u.mean_spread_m,
        u.all_blocked_steps,
        u.moved_around_wall
    );
    Ok(run.trajectory)
}

/// What the summary is made of, from a whole trajectory or from a stream.
#[derive(Debug, Clone)]
pub struct Summary {
    pub samples: usize,
    pub duration_s: f64,
    pub median_dt_s: f64,
    /// Footsteps taken (`Trajectory::step_count`) and the path along them, m (`Trajectory::path_length_m`).
    pub step_count: usize,
    pub path_m: f64,
    /// First and last position, m, nav frame.
    pub first_m: Option<[f64; 3]>,
    pub last_m: [f64; 3],
    pub diagnostics: Diagnostics,
}

/// The summary as one JSON object on standard output (`--json`): the wasm `summary()`'s fields, with the file,
/// its samples and rate, and the import's notes and warnings.
pub fn print_summary_json(s: &Summary, file: &Path, notes: &[String], warnings: &[String]) {
    let m = metrics::misclosure(s.first_m.unwrap_or_default(), s.last_m, s.path_m);
    let json = serde_json::json!({
        "file": file.display().to_string(),
        "samples": s.samples,
        "sample_rate_hz": 1.0 / s.median_dt_s,
        "duration_s": s.duration_s,
        "distance_m": s.path_m,
        "steps": s.step_count,
        "misclosure": m,
        "diagnostics": s.diagnostics,
        "notes": notes,
        "warnings": warnings,
    });
    println!("{json}");
}

/// The summary lines: samples, steps, distance, misclosure, updates, and what the settings switched on.
pub fn print_summary(s: &Summary, settings: &TrackerSettings, file: &Path, to: &mut dyn Write) {
    // `Trajectory::loop_misclosure`'s figures.
    let (path_m, step_count) = (s.path_m, s.step_count);
    let m = metrics::misclosure(s.first_m.unwrap_or_default(), s.last_m, path_m);
    let d = &s.diagnostics;
    let _ = writeln!(to, "file          {}", file.display());
    let _ = writeln!(
        to,
        "samples       {} over {:.1} s ({:.1} Hz)",
        s.samples,
        s.duration_s,
        1.0 / s.median_dt_s
    );
    let _ = writeln!(to, "steps         {step_count}");
    let _ = writeln!(to, "distance      {path_m:.3} m");
    let _ = writeln!(
        to,
        "misclosure    {:.3} m horizontal ({:.2} %), {:.3} m 3-D ({:.2} %)",
        m.horizontal_m, m.horizontal_percent, m.full_m, m.full_percent
    );
    let _ = writeln!(
        to,
        "stance        {:.1} % of samples; {} ZUPTs, {} HDR updates; mean ZUPT NIS {:.2}",
        100.0 * d.stance_samples as f64 / d.samples.max(1) as f64,
        d.zupt_updates,
        d.hdr_updates,
        d.zupt_mean_nis
    );
    if d.moving_stances > 0 {
        let _ = writeln!(
            to,
            "moving        {} stances began with the foot still moving: their ZUPTs waited until it slowed",
            d.moving_stances
        );
    }
    if d.filled_stances > 0 {
        let _ = writeln!(
            to,
            "filled        {} stances missed by the detector's threshold, found by its shallower one in a long swing",
            d.filled_stances
        );
    }
    if settings.ekf.hde_enabled {
        let _ = writeln!(
            to,
            "hde           {} of {} strides pulled onto the dominant directions",
            d.hde_updates,
            step_count.saturating_sub(1)
        );
    }
    if settings.ekf.init_gyro_bias_from_rest {
        let scatter = d.init_gyro_scatter_radps.to_degrees();
        if d.init_gyro_bias_from_rest {
            let b = d.final_gyro_bias_radps.map(f64::to_degrees);
            let _ = writeln!(
                to,
                "gyro bias     from the still start (scatter {scatter:.3} deg/s): final ({:.3}, {:.3}, {:.3}) deg/s",
                b[0], b[1], b[2]
            );
        } else {
            let _ = writeln!(
                to,
                "gyro bias     not from the start: it scatters by {scatter:.3} deg/s, over ekf.init_still_gyro_std_dps = {}",
                settings.ekf.init_still_gyro_std_dps
            );
        }
    }
    if d.gyro_clipped_runs_repaired + d.gyro_clipped_runs_unrepaired > 0 {
        let _ = writeln!(
                to,
            "gyro clipping {} runs at the gyro's range repaired from the samples either side, {} left as measured",
            d.gyro_clipped_runs_repaired, d.gyro_clipped_runs_unrepaired
        );
    }
    if d.gaps.count > 0 {
        let g = &d.gaps;
        let _ = writeln!(
            to,
            "gaps          {} of 1.5 sample periods or more, {:.3} s lost in all, the longest {:.3} s from {:.3} s: \
             {} bridged (the lost samples interpolated), {} longer than ekf.max_dt_s = {} s capped to one step, \
             {} longer than ekf.gap_restart_s = {} s restarted (velocity at rest)",
            g.count,
            g.lost_s,
            g.longest_s,
            g.longest_from_s,
            d.bridged_gaps,
            d.capped_steps,
            settings.ekf.max_dt_s,
            g.restarts,
            settings.ekf.gap_restart_s
        );
    }
    if !d.init_at_rest {
        warn(format!(
            "the first {} s are not at rest; the initial attitude may be off",
            settings.ekf.init_duration_s
        ));
    }
}

/// Per-step errors against measured footprints (gdins: `_gcp.csv` and the stride-index file), both alignments,
/// and the error budget.
fn print_footprint_errors(t: &Trajectory, fp: &Path, fs: &Path) -> Result<(), Error> {
    let (fp_name, fs_name) = (fp.display().to_string(), fs.display().to_string());
    let (fp_bytes, fs_bytes) = (read(fp)?, read(fs)?);
    let (truth, idx) =
        metrics::truth::indexed_footprints(&[(&fp_name, &fp_bytes), (&fs_name, &fs_bytes)])?;
    let e = metrics::footprint_errors(&t.pos_in_nav_m, &truth, &idx)?;
    for (name, s) in [
        ("first-step alignment", &e.first_step),
        ("best-fit rotation", &e.best_fit),
    ] {
        println!(
            "footprints    {name}: mean {:.3} m, max {:.3} m, final {:.3} m ({:.2} % of {:.1} m), cumulative {:.2} m·step",
            s.mean_m,
            s.max_m,
            s.final_m,
            s.final_percent,
            s.travelled_m.last().copied().unwrap_or(0.0),
            s.cumulative_m
        );
    }
    println!("footprints    {}", e.budget);
    if let Some(c) =
        metrics::footprint_coverage_95(&t.pos_in_nav_m, &t.pos_cov_xx_xy_yy_zz_m2, &truth, &idx)
    {
        println!(
            "footprints    {:.0} % inside the filter's own 95 % horizontal region (a consistent filter: about 95 %)",
            100.0 * c
        );
    }
    Ok(())
}

/// Write `text()` to `path` when one was given.
/// The whole walk's trajectory to `--out`: CSV, or Arrow IPC for a `.arrow` name (every column).
fn write_trajectory(path: &Option<PathBuf>, t: &Trajectory) -> Result<(), Error> {
    match path {
        Some(p) if crate::arrow_out::is_arrow(p) => {
            let columns = footpath::export::TrajectoryColumns::default();
            let mut a = crate::arrow_out::ArrowTrajectory::create(p, &columns)?;
            let samples: Vec<_> = (0..t.time_s.len()).map(|i| t.sample(i)).collect();
            a.push(&samples)?;
            a.commit()
        }
        _ => write(path, || footpath::export::trajectory_csv(t)),
    }
}

fn write(path: &Option<PathBuf>, text: impl FnOnce() -> String) -> Result<(), Error> {
    match path {
        Some(p) => std::fs::write(p, text()).map_err(|e| file_error(p, e)),
        None => Ok(()),
    }
}
