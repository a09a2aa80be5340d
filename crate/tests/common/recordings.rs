// The real recordings of ../shared/data and their figures under one configuration: shared by
// `crate/tests/datasets.rs` (which asserts them) and `crate/examples/datasets.rs` (which prints them for any
// settings file, to fit on part of the recordings and grade on the rest).
#![allow(dead_code)]
use footpath::calibration::calibrate_and_average;
use footpath::estimator::{track, TrackerSettings, Trajectory};
use footpath::eval::metrics::{
    footprint_coverage_95, footprint_errors, misclosure, path_errors, truth,
};
use footpath::recording::{import_csv, ColumnMap};
use std::path::{Path, PathBuf};

/// `../shared/data` (or `FOOTPATH_SHARED_DATA`), or `None` with a message when it is absent.
pub fn data_dir() -> Option<PathBuf> {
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

pub fn column_map(name: &str) -> ColumnMap {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../docs/column-maps")
        .join(name);
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

pub fn run(path: &Path, map: Option<&ColumnMap>, settings: &TrackerSettings) -> Trajectory {
    let bytes = std::fs::read(path).unwrap();
    let (rec, _) = import_csv(&path.display().to_string(), &bytes, map).unwrap();
    let samples = calibrate_and_average(&rec, None).unwrap();
    track(&samples, None, settings).unwrap()
}

/// One recording with ground truth, and how it is graded.
#[derive(Debug, Clone)]
pub enum Recording {
    /// gdins walk `n`: footprints with their stance samples.
    Gdins { n: u32 },
    /// A pyshoe-vicon trial: Vicon at every sample. `kind` is the activity from `trials.csv`.
    Pyshoe {
        trial: String,
        kind: String,
        tuned_shoe_armse_m: f64,
    },
    /// An x-io loop (start and end in the same place).
    Xio { file: &'static str },
    /// A gaitmap foot with its stride borders and heel marker.
    Gaitmap { foot: &'static str },
}

impl Recording {
    pub fn name(&self) -> String {
        match self {
            Recording::Gdins { n } => format!("gdins {n}"),
            Recording::Pyshoe { trial, .. } => format!("pyshoe {trial}"),
            Recording::Xio { file } => format!("x-io {file}"),
            Recording::Gaitmap { foot } => format!("gaitmap {foot}"),
        }
    }

    /// walking, running, stairs, crawling, loop or strides: the group a rule is fitted or graded on.
    pub fn kind(&self) -> String {
        match self {
            Recording::Gdins { n: 35 } => "running".into(),
            Recording::Gdins { .. } => "walking".into(),
            Recording::Pyshoe { kind, .. } => kind.clone(),
            Recording::Xio { .. } | Recording::Gaitmap { .. } => "walking".into(),
        }
    }
}

/// Every recording in `d`: gdins 31–40, the 27 pyshoe-vicon trials, x-io, gaitmap.
pub fn all(d: &Path) -> Vec<Recording> {
    let mut out: Vec<Recording> = [31, 32, 33, 35, 38, 40]
        .into_iter()
        .map(|n| Recording::Gdins { n })
        .collect();
    out.extend(pyshoe_trials(d));
    out.extend(["short_walk.csv", "long_walk.csv"].map(|file| Recording::Xio { file }));
    out.extend(["left", "right"].map(|foot| Recording::Gaitmap { foot }));
    out
}

/// The pyshoe-vicon trials listed in its `trials.csv`.
pub fn pyshoe_trials(d: &Path) -> Vec<Recording> {
    let text = std::fs::read_to_string(d.join("pyshoe-vicon/trials.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (kind, shoe) = (col("activity"), col("armse_m_shoe"));
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            Recording::Pyshoe {
                trial: c[0].to_string(),
                kind: c[kind].to_string(),
                tuned_shoe_armse_m: c[shoe].parse().unwrap(),
            }
        })
        .collect()
}

/// The figures of one recording under one configuration; `None` where the recording has no such truth.
#[derive(Debug, Clone, Default)]
pub struct Figures {
    pub name: String,
    pub kind: String,
    /// gdins: first-step-aligned mean per-step error, m, and final error, % of the distance.
    pub mean_step_m: Option<f64>,
    pub final_percent: Option<f64>,
    /// gdins: footprints (the start included).
    pub footprints: Option<usize>,
    /// pyshoe-vicon: ARMSE, m, the height RMS error, m, and pyshoe's per-trial-tuned SHOE ARMSE, m.
    pub armse_m: Option<f64>,
    pub height_rms_m: Option<f64>,
    pub tuned_shoe_armse_m: Option<f64>,
    /// pyshoe-vicon: median over the strides of our stride length over Vicon's, between the same two
    /// mid-stance samples (strides of 0.3 m or more by Vicon): below 1 where the tracker shortens strides.
    pub stride_ratio: Option<f64>,
    /// x-io: 3-D loop misclosure, % of the path.
    pub misclosure_percent: Option<f64>,
    /// gaitmap: stride-length mean absolute error, m.
    pub stride_mae_m: Option<f64>,
    /// Steps the tracker found (stances after the first).
    pub steps: usize,
    pub zupt_mean_nis: f64,
    /// Share of footprints (gdins) or samples (pyshoe) inside the filter's own 95 % horizontal region.
    pub coverage_95: Option<f64>,
    /// Vertical extent of the track, m (max − min height).
    pub height_range_m: f64,
    /// gdins: the error budget under first-step alignment (stride direction against stride length).
    pub budget: Option<String>,
}

impl Figures {
    /// One line: the recording and each figure it has.
    pub fn line(&self) -> String {
        let mut s = format!("{:<32} {:<20}", self.name, self.kind);
        let mut add = |label: &str, v: Option<f64>, digits: usize| {
            if let Some(v) = v {
                s.push_str(&format!(" {label} {v:.digits$}"));
            }
        };
        add("mean_m", self.mean_step_m, 3);
        add("final_%", self.final_percent, 2);
        add("armse_m", self.armse_m, 3);
        add("tuned_shoe_m", self.tuned_shoe_armse_m, 3);
        add("height_rms_m", self.height_rms_m, 3);
        add("stride_ratio", self.stride_ratio, 3);
        add("misclosure_%", self.misclosure_percent, 3);
        add("stride_mae_m", self.stride_mae_m, 3);
        add("footprints", self.footprints.map(|f| f as f64), 0);
        add("steps", Some(self.steps as f64), 0);
        add("nis", Some(self.zupt_mean_nis), 2);
        add("height_range_m", Some(self.height_range_m), 2);
        add("coverage_%", self.coverage_95.map(|c| 100.0 * c), 0);
        s
    }
}

/// Track `r` with `settings` and grade it against its truth.
pub fn evaluate(d: &Path, r: &Recording, settings: &TrackerSettings) -> Figures {
    let mut f = Figures {
        name: r.name(),
        kind: r.kind(),
        ..Figures::default()
    };
    let finish = |f: &mut Figures, t: &Trajectory| {
        f.steps = t.steps.len().saturating_sub(1);
        f.zupt_mean_nis = t.diagnostics.zupt_mean_nis;
        let z = t.pos_in_nav_m.iter().map(|p| p[2]);
        f.height_range_m = z.clone().fold(f64::MIN, f64::max) - z.fold(f64::MAX, f64::min);
    };
    match r {
        Recording::Gdins { n } => {
            let dir = d.join("gdins-footprints");
            let t = run(
                &dir.join(format!("SensorConnectData_{n}.csv")),
                Some(&column_map("gdins-sensorconnect.json")),
                settings,
            );
            let read =
                |s: &str| std::fs::read(dir.join(format!("SensorConnectData_{n}{s}"))).unwrap();
            let (gcp, idx) = (
                read("_gcp.csv"),
                read("_strideIndex_timestamp_gcpX_gcpY.csv"),
            );
            let (xy, idx) =
                truth::indexed_footprints(&[("gcp", &gcp[..]), ("idx", &idx[..])]).unwrap();
            let errors = footprint_errors(&t.pos_in_nav_m, &xy, &idx).unwrap();
            f.budget = Some(errors.budget.to_string());
            let e = errors.first_step;
            f.mean_step_m = Some(e.mean_m);
            f.final_percent = Some(e.final_percent);
            f.footprints = Some(xy.len());
            f.coverage_95 =
                footprint_coverage_95(&t.pos_in_nav_m, &t.pos_cov_xx_xy_yy_zz_m2, &xy, &idx);
            finish(&mut f, &t);
        }
        Recording::Pyshoe {
            trial,
            tuned_shoe_armse_m,
            ..
        } => {
            let dir = d.join("pyshoe-vicon");
            let t = run(&dir.join(format!("{trial}.csv")), None, settings);
            let file = format!("{trial}_vicon.csv");
            let vicon =
                truth::positions_xyz(&file, &std::fs::read(dir.join(&file)).unwrap()).unwrap();
            // The README: Vicon's x-y plane is mirrored against a z-up frame; flip y.
            let vicon: Vec<[f64; 3]> = vicon.iter().map(|p| [p[0], -p[1], p[2]]).collect();
            if let Some(e) = path_errors(&t.pos_in_nav_m, &t.pos_cov_xx_xy_yy_zz_m2, &vicon, 0.8) {
                f.armse_m = Some(e.armse_m);
                f.height_rms_m = Some(e.height_rms_m);
                f.coverage_95 = Some(e.coverage_95);
            }
            f.tuned_shoe_armse_m = Some(*tuned_shoe_armse_m);
            f.stride_ratio = stride_ratio(&t, &vicon);
            finish(&mut f, &t);
        }
        Recording::Xio { file } => {
            let t = run(&d.join("xio-gait-tracking").join(file), None, settings);
            let m = misclosure(
                t.pos_in_nav_m[0],
                *t.pos_in_nav_m.last().unwrap(),
                t.path_length_m(),
            );
            f.misclosure_percent = Some(m.full_percent);
            finish(&mut f, &t);
        }
        Recording::Gaitmap { foot } => {
            let dir = d.join("gaitmap-example");
            let t = run(
                &dir.join("imu_sample.csv"),
                Some(&column_map(&format!("gaitmap-{foot}.json"))),
                settings,
            );
            let borders = std::fs::read(dir.join("stride_borders_sample.csv")).unwrap();
            let mocap = std::fs::read(dir.join("mocap_sample.csv")).unwrap();
            let strides = truth::stride_borders("borders", &borders, foot).unwrap();
            let marker = if *foot == "left" { "L_FCC" } else { "R_FCC" };
            let heel = truth::mocap_marker_xy("mocap", &mocap, marker).unwrap();
            // The IMU runs at 204.8 Hz, the motion capture at 100 Hz.
            let at = |i: usize| heel[((i as f64) / 204.8 * 100.0).round() as usize];
            let length = |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]).hypot(b[1] - a[1]);
            let errors: Vec<f64> = strides
                .iter()
                .filter_map(|&(s, e)| {
                    let truth_m = length(at(s), at(e));
                    let (p, q) = (t.pos_in_nav_m[s], t.pos_in_nav_m[e]);
                    truth_m
                        .is_finite()
                        .then(|| (length([p[0], p[1]], [q[0], q[1]]) - truth_m).abs())
                })
                .collect();
            f.stride_mae_m = Some(errors.iter().sum::<f64>() / errors.len() as f64);
            finish(&mut f, &t);
        }
    }
    f
}

/// Median of |ours| / |Vicon| over the strides between successive mid-stance samples, horizontal, where
/// Vicon's stride is at least 0.3 m (a stride is rigid-body motion of the foot between two rests, so the
/// marker's and the sensor's displacements agree).
fn stride_ratio(t: &Trajectory, vicon: &[[f64; 3]]) -> Option<f64> {
    let horizontal = |a: [f64; 3], b: [f64; 3]| (b[0] - a[0]).hypot(b[1] - a[1]);
    let ratios: Vec<f64> = t
        .steps
        .windows(2)
        .filter_map(|w| {
            let (i, j) = (w[0].index, w[1].index);
            let truth_m = horizontal(*vicon.get(i)?, *vicon.get(j)?);
            let ours_m = horizontal(t.pos_in_nav_m[i], t.pos_in_nav_m[j]);
            (truth_m >= 0.3).then(|| ours_m / truth_m)
        })
        .collect();
    (!ratios.is_empty()).then(|| quantile(&ratios, 0.5))
}

/// Evaluate every recording on all cores (std threads; the order of the input is kept).
pub fn evaluate_all(
    d: &Path,
    recordings: &[Recording],
    settings: &TrackerSettings,
) -> Vec<Figures> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let out = std::sync::Mutex::new(vec![Figures::default(); recordings.len()]);
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(r) = recordings.get(i) else { break };
                let f = evaluate(d, r, settings);
                out.lock().unwrap()[i] = f;
            });
        }
    });
    out.into_inner().unwrap()
}

/// The median and the `q` quantile (0..1, nearest rank) of `v`.
pub fn quantile(v: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1]
}
