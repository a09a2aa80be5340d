//! `footpath simulate-session`: a simulated calibration session and its truth.
use crate::args::SimulateSessionArgs;
use crate::inputs::*;
use footpath::recording::write_footpath_csv;
use footpath::Error;
use std::path::PathBuf;

pub fn run(args: SimulateSessionArgs) -> Result<(), Error> {
    let SimulateSessionArgs {
        config,
        seed,
        out,
        counts,
    } = args;
    use footpath::eval::simulator::calibration_session::{
        simulate_calibration_session, CalibrationSessionSettings,
    };
    let settings: CalibrationSessionSettings = load_json(&config, "session settings")?;
    let sensors = footpath::eval::simulator::scene::SensorSettings::default();
    let s = simulate_calibration_session(&settings, &sensors, seed)?;
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let write = |p: PathBuf, text: String| std::fs::write(&p, text).map_err(|e| file_error(p, e));
    let recording = match counts {
        true => footpath::eval::simulator::counts::board_counts(&s.recording),
        false => s.recording.clone(),
    };
    write(out.clone(), write_footpath_csv(&recording))?;
    write(
        out.with_file_name(format!("{stem}.truth.json")),
        serde_json::to_string_pretty(&s.truth).expect("serialisable"),
    )?;
    let mut seg = String::from("kind,first sample,last sample\n");
    for g in &s.segments {
        seg.push_str(&format!(
            "{},{},{}\n",
            serde_json::to_string(&g.kind).unwrap().trim_matches('"'),
            g.first,
            g.last
        ));
    }
    write(out.with_file_name(format!("{stem}.segments.csv")), seg)?;
    println!(
        "calibration session, seed {seed}: {:.1} s, {} samples, {} static poses, rotations of {} deg{}",
        s.recording.duration_s(),
        s.recording.len(),
        settings.poses,
        s.rotation_angles_deg.iter().map(|a| format!("{a:.0}")).collect::<Vec<_>>().join(", "),
        if counts { "; in counts (256 per g, 14.375 per deg/s, with zero offsets)" } else { "" }
    );

    Ok(())
}
