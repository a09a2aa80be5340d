//! `footpath simulate`: a simulated walk of a scene and its truth.
use crate::args::SimulateArgs;
use crate::inputs::*;
use footpath::eval::simulator::{simulate, Scene};
use footpath::recording::write_footpath_csv;
use footpath::Error;
use std::path::Path;

pub fn run(args: SimulateArgs) -> Result<(), Error> {
    let SimulateArgs {
        scene,
        seed,
        out,
        imu_model,
    } = args;
    let name = scene.display().to_string();
    let mut scene = Scene::from_json(&name, &String::from_utf8_lossy(&read(&scene)?))?;
    if let Some(kind) = imu_model {
        scene = scene.with_imu_model(kind);
    }
    let sim = simulate(&scene, seed)?;
    let sibling = |suffix: &str| {
        let stem = out.file_stem().map(|s| s.to_string_lossy().into_owned());
        out.with_file_name(format!("{}{suffix}", stem.unwrap_or_default()))
    };
    let write = |p: &Path, text: String| std::fs::write(p, text).map_err(|e| file_error(p, e));
    write(&out, write_footpath_csv(&sim.recording))?;
    write(&sibling(".truth.csv"), sim.truth.samples_csv())?;
    write(&sibling(".truth-steps.csv"), sim.truth.steps_csv())?;
    // The plan with the walk's true start, so `track --mode iup --map <stem>.map.json` runs as is.
    let mut plan = scene.map.clone();
    if let Some(s0) = sim.truth.left_steps.first() {
        plan.start = Some(footpath::systems::iup::StartPose {
            x_m: s0.pos_in_nav_m[0],
            y_m: s0.pos_in_nav_m[1],
            heading_deg: s0.heading_rad.to_degrees(),
            ..plan.start.unwrap_or_default()
        });
    }
    write(
        &sibling(".map.json"),
        serde_json::to_string_pretty(&plan).expect("serialisable"),
    )?;
    let rec = &sim.recording;
    println!(
        "scene {} seed {seed}: {:.1} s, {} samples, {} left steps, {:.1} m walked, {} ultrasound frames",
        scene.name,
        rec.duration_s(),
        rec.len(),
        sim.truth.left_steps.len().saturating_sub(1),
        sim.truth.left_path_length_m(),
        rec.ultrasound.len()
    );
    println!("wrote {} and its truth", out.display());

    Ok(())
}
