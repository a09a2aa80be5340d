//! `footpath track a.csv b.csv folder/`: many recordings on every core. Each is tracked as a single run would
//! be (streaming, on one thread, so the jobs are what runs in parallel); a failing file gets its error in its row
//! and the others go on. The summary table has a row per recording, in the order given.
use super::track_stream::{load_calibration, track_file, Outputs, Tracked};
use crate::args::TrackArgs;
use crate::inputs::*;
use footpath::estimator::TrackerSettings;
use footpath::eval::metrics;
use footpath::Error;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// True when the command line asks for a batch: more than one input, or a folder.
pub fn is_batch(args: &TrackArgs) -> bool {
    !args.more.is_empty() || args.input.file.is_dir()
}

pub fn run(args: &TrackArgs, settings: &TrackerSettings) -> Result<(), Error> {
    for (flag, given) in [
        ("--out", args.out.is_some()),
        ("--steps", args.steps.is_some()),
        ("--diagnostics", args.diagnostics.is_some()),
        ("--footprints", args.footprints.is_some()),
        ("--iup-steps", args.iup_steps.is_some()),
        ("--particles-out", args.particles_out.is_some()),
    ] {
        if given {
            return Err(flag_error(
                flag,
                "is for one recording; a batch writes each recording's outputs into --out-dir",
            ));
        }
    }
    if args.mode != "imu" {
        return Err(flag_error("--mode", "a batch runs --mode imu"));
    }
    let inputs = inputs(std::iter::once(&args.input.file).chain(&args.more))?;
    let columns = load_columns(&args.input.columns, args.input.sample_rate_hz)?;
    let calibration = load_calibration(&args.input.calibration)?;
    if let Some(d) = &args.out_dir {
        std::fs::create_dir_all(d).map_err(|e| file_error(d, e))?;
    }
    let names = output_names(&inputs);
    let columns_out = super::track_stream::out_columns(args)?;
    let jobs = match args.jobs {
        Some(0) => return Err(flag_error("--jobs", "must be at least 1")),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| flag_error("--jobs", e.to_string()))?;
    let bytes: u64 = inputs
        .iter()
        .map(|p| std::fs::metadata(p).map_or(0, |m| m.len()))
        .sum();
    let bar = indicatif::ProgressBar::new(bytes).with_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {bytes}/{total_bytes} {msg} ({eta} left)",
        )
        .expect("a valid template"),
    );
    let results: Vec<Result<Tracked, Error>> = pool.install(|| {
        inputs
            .par_iter()
            .zip(&names)
            .map(|(file, name)| {
                let outputs = Outputs {
                    columns: columns_out.clone(),
                    out: args
                        .out_dir
                        .as_ref()
                        .map(|d| d.join(format!("{name}.trajectory.{}", args.out_format))),
                    steps: args
                        .out_dir
                        .as_ref()
                        .map(|d| d.join(format!("{name}.steps.csv"))),
                    diagnostics: None,
                };
                let r = track_file(
                    file,
                    columns.as_ref(),
                    calibration.as_ref(),
                    settings,
                    &outputs,
                    false,
                );
                bar.inc(std::fs::metadata(file).map_or(0, |m| m.len()));
                bar.set_message(format!("{} done", file.display()));
                r
            })
            .collect()
    });
    bar.finish_and_clear();
    let table = summary_table(&inputs, &results)?;
    match &args.summary {
        Some(p) => std::fs::write(p, &table).map_err(|e| file_error(p, e))?,
        None => print!("{table}"),
    }
    let failed = results.iter().filter(|r| r.is_err()).count();
    eprintln!(
        "tracked {} of {} recordings{}",
        inputs.len() - failed,
        inputs.len(),
        args.summary
            .as_ref()
            .map_or(String::new(), |p| format!("; summary in {}", p.display()))
    );
    if failed > 0 {
        return Err(Error::File {
            file: args
                .summary
                .as_ref()
                .map_or("the summary".into(), |p| p.display().to_string()),
            message: format!(
                "{failed} of {} recordings failed; their rows give the errors",
                inputs.len()
            ),
        });
    }
    Ok(())
}

/// The recordings: files as given, and the `.csv` files directly inside each folder, sorted by name.
fn inputs<'a>(paths: impl Iterator<Item = &'a PathBuf>) -> Result<Vec<PathBuf>, Error> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| file_error(p, e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    f.is_file() && f.extension().is_some_and(|x| x.eq_ignore_ascii_case("csv"))
                })
                .collect();
            if found.is_empty() {
                return Err(file_error(p, "the folder holds no .csv file"));
            }
            found.sort();
            out.extend(found);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// Each input's name for its outputs: the file's stem, with `-2`, `-3`, ... where two stems are the same.
fn output_names(inputs: &[PathBuf]) -> Vec<String> {
    let mut seen = std::collections::HashMap::<String, usize>::new();
    inputs
        .iter()
        .map(|p| {
            let stem = p
                .file_stem()
                .map_or("recording".into(), |s| s.to_string_lossy().into_owned());
            let n = seen.entry(stem.clone()).or_insert(0);
            *n += 1;
            if *n == 1 {
                stem
            } else {
                format!("{stem}-{n}")
            }
        })
        .collect()
}

/// The summary table: a row per recording, its figures or its error.
fn summary_table(inputs: &[PathBuf], results: &[Result<Tracked, Error>]) -> Result<String, Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let csv_error = |e: csv::Error| file_error(Path::new("summary"), e);
    w.write_record([
        "file",
        "samples",
        "duration (s)",
        "steps",
        "distance (m)",
        "misclosure (m)",
        "misclosure (%)",
        "mean ZUPT NIS",
        "warnings",
        "error",
    ])
    .map_err(csv_error)?;
    for (file, r) in inputs.iter().zip(results) {
        let name = file.display().to_string();
        let row = match r {
            Ok(t) => {
                let s = &t.summary;
                count_warnings(t.warnings.len());
                let m = metrics::misclosure(s.first_m.unwrap_or_default(), s.last_m, s.path_m);
                vec![
                    name,
                    s.samples.to_string(),
                    format!("{:.3}", s.duration_s),
                    s.step_count.to_string(),
                    format!("{:.3}", s.path_m),
                    format!("{:.3}", m.horizontal_m),
                    format!("{:.2}", m.horizontal_percent),
                    format!("{:.2}", s.diagnostics.zupt_mean_nis),
                    t.warnings.join(" | "),
                    String::new(),
                ]
            }
            Err(e) => {
                count_warnings(1);
                let mut row = vec![name];
                row.extend(std::iter::repeat_n(String::new(), 8));
                row.push(e.to_string());
                row
            }
        };
        w.write_record(&row).map_err(csv_error)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| file_error(Path::new("summary"), e))?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}
