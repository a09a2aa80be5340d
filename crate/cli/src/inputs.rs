//! Reading the inputs: files, column maps, settings, calibration files, floor plans. Errors name the file.
use crate::args::InputArgs;
use footpath::calibration::CalibrationFile;
use footpath::estimator::TrackerSettings;
use footpath::recording::{import_csv, ColumnMap, ImportReport};
use footpath::Error;
use std::path::{Path, PathBuf};

/// A file that could not be read or written, with what the system said.
pub fn file_error(path: impl AsRef<Path>, e: impl std::fmt::Display) -> Error {
    Error::File {
        file: path.as_ref().display().to_string(),
        message: e.to_string(),
    }
}

/// A command-line flag that is wrong, and what it should be.
pub fn flag_error(flag: &str, message: impl Into<String>) -> Error {
    Error::Flag {
        flag: flag.into(),
        message: message.into(),
    }
}

/// The whole of a file.
pub fn read(path: &Path) -> Result<Vec<u8>, Error> {
    std::fs::read(path).map_err(|e| file_error(path, e))
}

/// The column map of `--columns` (a file or inline JSON) with `--sample-rate-hz` as its time source, or `None`
/// when neither is given (the columns are recognised from the header).
pub fn load_columns(
    arg: &Option<String>,
    sample_rate_hz: Option<f64>,
) -> Result<Option<ColumnMap>, Error> {
    let mut map = read_columns(arg)?;
    if let Some(rate) = sample_rate_hz {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(flag_error(
                "--sample-rate-hz",
                format!("must be a positive number of Hz, got {rate}"),
            ));
        }
        let m = map.get_or_insert_with(ColumnMap::default);
        if m.time.is_some() {
            return Err(flag_error(
                "--sample-rate-hz",
                "the column map (--columns) already gives the time; give one of the two",
            ));
        }
        m.time = Some(footpath::recording::TimeSource::Rate {
            sample_rate_hz: rate,
        });
    }
    Ok(map)
}

fn read_columns(arg: &Option<String>) -> Result<Option<ColumnMap>, Error> {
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
        .map_err(|e| footpath::error::json_error(&label, "column map", &e))
}

/// The recording (its import notes and warnings printed on standard error, and returned for `--json`) and the
/// calibration file.
pub fn load_input(
    input: &InputArgs,
) -> Result<
    (
        footpath::recording::Recording,
        Option<CalibrationFile>,
        ImportReport,
    ),
    Error,
> {
    let columns = load_columns(&input.columns, input.sample_rate_hz)?;
    let name = input.file.display().to_string();
    let (rec, report) = match &input.gyro {
        Some(gyro) => {
            if columns.is_some() {
                return Err(flag_error(
                    "--gyro",
                    "the two files' columns are recognised by name: leave out --columns and --sample-rate-hz",
                ));
            }
            footpath::recording::separate_sensors::import_separate(
                &name,
                &read(&input.file)?,
                &gyro.display().to_string(),
                &read(gyro)?,
            )?
        }
        None => import_csv(&name, &read(&input.file)?, columns.as_ref())?,
    };
    print_import_notes(&report.notes, &report.warnings);
    let calibration = match &input.calibration {
        Some(p) => Some(CalibrationFile::from_json(
            &p.display().to_string(),
            &String::from_utf8_lossy(&read(p)?),
        )?),
        None => None,
    };
    Ok((rec, calibration, report))
}

/// Warnings printed so far in this run, for `--strict` (exit status 3 when any was).
static WARNINGS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Print a warning on standard error (`warning: …`) and count it.
pub fn warn(message: impl std::fmt::Display) {
    WARNINGS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    eprintln!("warning: {message}");
}

/// Count warnings that were reported elsewhere (a batch's summary table), for `--strict`.
pub fn count_warnings(n: usize) {
    WARNINGS.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
}

/// Warnings printed or reported in this run.
pub fn warnings_reported() -> usize {
    WARNINGS.load(std::sync::atomic::Ordering::Relaxed)
}

/// What the import inferred (`note:`) and what it changed or doubts (`warning:`), on standard error.
pub fn print_import_notes(notes: &[String], warnings: &[String]) {
    for n in notes {
        eprintln!("note: {n}");
    }
    for w in warnings {
        warn(w);
    }
}

/// A settings file (`what` names it in errors, with file:line:column), inline JSON (a `path` starting with `{`,
/// named `--config`), or the defaults without one.
pub fn load_json<T: serde::de::DeserializeOwned + Default>(
    path: &Option<PathBuf>,
    what: &str,
) -> Result<T, Error> {
    match path {
        Some(p) if p.to_string_lossy().trim_start().starts_with('{') => {
            serde_json::from_str(&p.to_string_lossy())
                .map_err(|e| footpath::error::json_error("--config", what, &e))
        }
        Some(p) => serde_json::from_slice(&read(p)?)
            .map_err(|e| footpath::error::json_error(&p.display().to_string(), what, &e)),
        None => Ok(T::default()),
    }
}

/// The tracker settings: `--config` (a file or inline JSON), then each `--set key=value`, then their checks.
pub fn load_settings(config: &Option<PathBuf>, set: &[String]) -> Result<TrackerSettings, Error> {
    let settings: TrackerSettings = load_json(config, "settings")?;
    if set.is_empty() {
        return Ok(settings);
    }
    let mut value = serde_json::to_value(&settings).expect("settings serialise");
    // One at a time, so a value of the wrong type is blamed on its own setting.
    for assignment in set {
        crate::overrides::apply_all(&mut value, std::slice::from_ref(assignment))?;
        if let Err(e) = serde_json::from_value::<TrackerSettings>(value.clone()) {
            let path = assignment.split_once('=').map_or("", |(p, _)| p.trim());
            return Err(Error::Setting {
                name: path.to_string(),
                message: format!("--set {assignment}: {e}"),
            });
        }
    }
    let settings: TrackerSettings = serde_json::from_value(value).expect("checked above");
    settings.validate()?;
    Ok(settings)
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
) -> Result<IupInputs, Error> {
    let Some(map) = map else {
        return Err(flag_error(
            "--mode iup",
            "needs --map plan.json (or plan.svg with --svg-scale)",
        ));
    };
    let name = map.display().to_string();
    let text = std::fs::read_to_string(map).map_err(|e| file_error(&name, e))?;
    let mut plan = if name.to_ascii_lowercase().ends_with(".svg") {
        let Some(scale) = svg_scale else {
            return Err(Error::File {
                file: name,
                message: "an SVG floor plan needs --svg-scale (metres per SVG unit)".into(),
            });
        };
        let (plan, skipped) =
            footpath::systems::iup::svg::floor_plan_from_svg(&name, &text, scale)?;
        if !skipped.is_empty() {
            warn(format!(
                "{name}: skipped {} curved or text elements ({})",
                skipped.len(),
                skipped.join(", ")
            ));
        }
        plan
    } else {
        footpath::systems::iup::FloorPlan::from_json(&name, &text)?
    };
    if let Some(s) = start {
        let v: Vec<f64> = s
            .split(',')
            .map(|t| t.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| flag_error("--start", format!("`{s}`: expected x_m,y_m,heading_deg")))?;
        let [x_m, y_m, heading_deg] = v[..] else {
            return Err(flag_error(
                "--start",
                format!("`{s}`: expected three numbers x_m,y_m,heading_deg"),
            ));
        };
        if !v.iter().all(|x| x.is_finite()) {
            return Err(flag_error(
                "--start",
                format!("`{s}`: x_m, y_m and heading_deg must be finite numbers"),
            ));
        }
        // The floor plans' own bound on coordinates (100 km), and a heading of at most a turn either way.
        if x_m.abs() > 1e5 || y_m.abs() > 1e5 || heading_deg.abs() > 360.0 {
            return Err(flag_error(
                "--start",
                format!("`{s}`: x_m and y_m must be within 100 km of the plan's origin and heading_deg within ±360"),
            ));
        }
        plan.start = Some(footpath::systems::iup::StartPose {
            x_m,
            y_m,
            heading_deg,
            ..plan.start.unwrap_or_default()
        });
    }
    let Some(start) = plan.start.clone() else {
        return Err(Error::File {
            file: name,
            message: "the plan has no `start`; give --start x_m,y_m,heading_deg".into(),
        });
    };
    plan.validate(&name)?;
    let ps: footpath::systems::iup::particle_settings::ParticleSettings =
        load_json(pf_config, "particle settings")?;
    ps.validate()?;
    Ok((plan, start, ps))
}

/// An output file that is whole or absent: written to `<file>.partial` and renamed when [`PartialFile::commit`]
/// is called; dropped without it (an error on the way), the partial file is removed and an older `<file>`
/// stays. A device, a pipe or a symbolic link (`/dev/stdout`, `/dev/null`) is written as it is.
pub struct PartialFile {
    file: Option<std::fs::File>,
    path: PathBuf,
    partial: Option<PathBuf>,
}

/// A path written through as it is, not by a rename: a symbolic link (`/dev/stdout` is one), a device or a pipe.
pub fn is_stream(path: &Path) -> bool {
    std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink())
        || (path.exists() && !path.is_file())
}

impl PartialFile {
    pub fn create(path: &Path) -> Result<Self, Error> {
        if is_stream(path) {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| file_error(path, e))?;
            return Ok(Self {
                file: Some(file),
                path: path.to_path_buf(),
                partial: None,
            });
        }
        let mut partial = path.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        let file = std::fs::File::create(&partial).map_err(|e| file_error(&partial, e))?;
        Ok(Self {
            file: Some(file),
            path: path.to_path_buf(),
            partial: Some(partial),
        })
    }

    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), Error> {
        use std::io::Write;
        let name = self.partial.as_ref().unwrap_or(&self.path);
        match self.file.as_mut() {
            Some(f) => f.write_all(bytes).map_err(|e| file_error(name, e)),
            None => Ok(()),
        }
    }

    /// Close the file and give it its name.
    pub fn commit(mut self) -> Result<(), Error> {
        drop(self.file.take());
        if let Some(partial) = self.partial.take() {
            std::fs::rename(&partial, &self.path).map_err(|e| file_error(&self.path, e))?;
        }
        Ok(())
    }
}

/// For writers that take `std::io::Write` (the Arrow IPC writer).
impl std::io::Write for PartialFile {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        match self.file.as_mut() {
            Some(f) => f.write(bytes),
            None => Ok(bytes.len()),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.file.as_mut().map_or(Ok(()), |f| f.flush())
    }
}

impl Drop for PartialFile {
    fn drop(&mut self) {
        drop(self.file.take());
        if let Some(partial) = self.partial.take() {
            let _ = std::fs::remove_file(partial);
        }
    }
}
