//! Reading the inputs: files, column maps, settings, calibration files, floor plans. Errors name the file.
use crate::args::InputArgs;
use footpath::calibration::CalibrationFile;
use footpath::estimator::TrackerSettings;
use footpath::recording::{import_csv, ColumnMap};
use std::path::{Path, PathBuf};

pub fn read(path: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))
}

pub fn load_columns(arg: &Option<String>) -> Result<Option<ColumnMap>, String> {
    let Some(arg) = arg else { return Ok(None) };
    let (label, text) = if arg.trim_start().starts_with('{') {
        ("--columns".to_string(), arg.clone())
    } else {
        (
            arg.clone(),
            String::from_utf8_lossy(&read(Path::new(arg))?).into_owned(),
        )
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| format!("{label}:{}:{}: column map: {e}", e.line(), e.column()))
}

pub fn load_input(
    input: &InputArgs,
) -> Result<(footpath::recording::Recording, Option<CalibrationFile>), String> {
    let columns = load_columns(&input.columns)?;
    let name = input.file.display().to_string();
    let (rec, report) =
        import_csv(&name, &read(&input.file)?, columns.as_ref()).map_err(|e| e.to_string())?;
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    let calibration = match &input.calibration {
        Some(p) => Some(
            CalibrationFile::from_json(
                &p.display().to_string(),
                &String::from_utf8_lossy(&read(p)?),
            )
            .map_err(|e| e.to_string())?,
        ),
        None => None,
    };
    Ok((rec, calibration))
}

/// A settings file (`what` names it in errors, with file:line:column), or the defaults without one.
pub fn load_json<T: serde::de::DeserializeOwned + Default>(
    path: &Option<PathBuf>,
    what: &str,
) -> Result<T, String> {
    match path {
        Some(p) => serde_json::from_slice(&read(p)?)
            .map_err(|e| format!("{}:{}:{}: {what}: {e}", p.display(), e.line(), e.column())),
        None => Ok(T::default()),
    }
}

pub fn load_settings(config: &Option<PathBuf>) -> Result<TrackerSettings, String> {
    load_json(config, "settings")
}

/// What `--mode iup` runs on: the floor plan, the start pose and the particle filter's settings.
pub type IupInputs = (
    footpath::systems::iup::FloorPlan,
    footpath::systems::iup::StartPose,
    footpath::systems::iup::particle_settings::ParticleSettings,
);

/// The floor plan (JSON or SVG), start pose and particle settings for `--mode iup`.
pub fn load_iup_inputs(
    map: &Option<PathBuf>,
    svg_scale: Option<f64>,
    start: &Option<String>,
    pf_config: &Option<PathBuf>,
) -> Result<IupInputs, String> {
    let Some(map) = map else {
        return Err("--mode iup needs --map plan.json (or plan.svg with --svg-scale)".into());
    };
    let name = map.display().to_string();
    let text = std::fs::read_to_string(map).map_err(|e| format!("{name}: {e}"))?;
    let mut plan = if name.to_ascii_lowercase().ends_with(".svg") {
        let Some(scale) = svg_scale else {
            return Err(format!(
                "{name}: an SVG floor plan needs --svg-scale (metres per SVG unit)"
            ));
        };
        let (plan, skipped) = footpath::systems::iup::svg::floor_plan_from_svg(&name, &text, scale)
            .map_err(|e| e.to_string())?;
        if !skipped.is_empty() {
            eprintln!(
                "warning: {name}: skipped {} curved or text elements ({})",
                skipped.len(),
                skipped.join(", ")
            );
        }
        plan
    } else {
        footpath::systems::iup::FloorPlan::from_json(&name, &text).map_err(|e| e.to_string())?
    };
    if let Some(s) = start {
        let v: Vec<f64> = s
            .split(',')
            .map(|t| t.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("--start {s}: expected x_m,y_m,heading_deg"))?;
        let [x_m, y_m, heading_deg] = v[..] else {
            return Err(format!(
                "--start {s}: expected three numbers x_m,y_m,heading_deg"
            ));
        };
        plan.start = Some(footpath::systems::iup::StartPose {
            x_m,
            y_m,
            heading_deg,
            ..plan.start.unwrap_or_default()
        });
    }
    let Some(start) = plan.start.clone() else {
        return Err(format!(
            "{name}: the plan has no `start`; give --start x_m,y_m,heading_deg"
        ));
    };
    plan.validate(&name).map_err(|e| e.to_string())?;
    let ps: footpath::systems::iup::particle_settings::ParticleSettings =
        load_json(pf_config, "particle settings")?;
    ps.validate().map_err(|e| e.to_string())?;
    Ok((plan, start, ps))
}
