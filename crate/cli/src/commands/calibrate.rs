//! `footpath calibrate`: §2.1 on a session of static poses and rotations; prints the tables, writes the file.
use crate::args::CalibrateArgs;
use crate::inputs::*;
use footpath::recording::import_csv;
use footpath::Error;

pub fn run(args: CalibrateArgs) -> Result<(), Error> {
    let CalibrateArgs {
        file,
        columns,
        sample_rate_hz,
        config,
        device,
        out,
    } = args;
    let settings: footpath::calibration::CalibrationSettings =
        load_json(&config, "calibration settings")?;
    let columns = load_columns(&columns, sample_rate_hz)?;
    let name = file.display().to_string();
    let (rec, report) = import_csv(&name, &read(&file)?, columns.as_ref())?;
    print_import_notes(&report.notes, &report.warnings);
    let mut cal = footpath::calibration::calibrate_session(&rec, &settings)
        .map_err(|e| file_error(&name, e))?;
    cal.file.date = today();
    if let Some(d) = device {
        cal.file.device = d;
    }
    print_calibration(&cal);
    std::fs::write(
        &out,
        serde_json::to_string_pretty(&cal.file).expect("serialisable"),
    )
    .map_err(|e| file_error(&out, e))?;
    println!("wrote {}", out.display());

    Ok(())
}

/// Today's date (UTC) as YYYY-MM-DD, from the system clock (the core has none).
pub fn today() -> String {
    let days = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() / 86_400)
        .unwrap_or(0) as i64;
    // Civil from days (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

fn print_calibration(cal: &footpath::calibration::SessionCalibration) {
    for r in &cal.reports {
        println!(
            "IMU {}: {} static poses, {} distinct orientations, E_a {}; {} rotations{}",
            r.imu,
            r.poses.len(),
            r.distinct_orientations,
            r.accel_model,
            r.rotations.len(),
            if r.gyro_scale_estimated {
                ", E_w estimated"
            } else {
                ", E_w = I (not observable)"
            }
        );
        println!("  pose  samples        |a| before (m/s^2)  error    |a_c| after  error");
        for (k, p) in r.poses.iter().enumerate() {
            println!(
                "  {:>4}  {:>6}-{:<6}  {:>10.4}       {:>+7.3} %  {:>10.4}  {:>+7.4} %",
                k + 1,
                p.first,
                p.last,
                p.norm_before_mps2,
                p.error_before_percent,
                p.norm_after_mps2,
                p.error_after_percent
            );
        }
        println!("  rotation  samples        net / turned (deg)  gravity error before  after (deg)  used");
        for (k, q) in r.rotations.iter().enumerate() {
            println!(
                "  {:>8}  {:>6}-{:<6}  {:>6.1} / {:>6.1}     {:>10.3}            {:>8.3}     {}",
                k + 1,
                q.first,
                q.last,
                q.angle_deg,
                q.turned_deg,
                q.error_before_deg,
                q.error_after_deg,
                if q.used { "yes" } else { "no" }
            );
        }
        println!("  parameters (value ± 1 sigma):");
        // Fixed point for SI entries near 1; a calibration of counts has entries of 10⁻³, shown in exponent form.
        let num = |v: f64, sign: bool| match (v != 0.0 && v.abs() < 0.01, sign) {
            (true, true) => format!("{v:+.4e}"),
            (true, false) => format!("{v:.2e}"),
            (false, true) => format!("{v:+.6}"),
            (false, false) => format!("{v:.6}"),
        };
        for p in r.accel_parameters.iter().chain(&r.gyro_parameters) {
            match p.std {
                Some(s) => println!(
                    "    {:<20} {:>12} ± {}",
                    p.name,
                    num(p.value, true),
                    num(s, false)
                ),
                None => println!(
                    "    {:<20} {:>12}   (no degrees of freedom left)",
                    p.name,
                    num(p.value, true)
                ),
            }
        }
        println!(
            "  after: |a_c| RMS error {:.4} % of g; gravity prediction RMS error {:.3} deg",
            r.accel_rms_percent, r.gyro_rms_deg
        );
        for w in &r.warnings {
            println!("  note: {w}");
        }
    }
}
