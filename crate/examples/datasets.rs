//! Every real recording in ../shared/data tracked with one settings file, one line each, then the summary the
//! issue's targets are stated in. For fitting a rule on part of the recordings and grading it on the rest:
//!
//!     cargo run --release -p footpath --example datasets -- [settings.json] [kind ...]
//!
//! `kind` keeps only those recordings: a kind (walking, running, stairs, crawling, "walking and running") or the
//! start of a name (gdins, pyshoe, x-io, gaitmap).
#[path = "../tests/common/recordings.rs"]
mod recordings;

use footpath::estimator::TrackerSettings;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (files, kinds): (Vec<&String>, Vec<&String>) =
        args.iter().partition(|a| a.ends_with(".json"));
    let settings: TrackerSettings = files.first().map_or_else(TrackerSettings::default, |p| {
        serde_json::from_slice(&std::fs::read(p).expect("read the settings"))
            .expect("settings JSON")
    });
    let Some(d) = recordings::data_dir() else {
        return;
    };
    let all: Vec<_> = recordings::all(&d)
        .into_iter()
        .filter(|r| {
            kinds.is_empty()
                || kinds
                    .iter()
                    .any(|k| **k == r.kind() || r.name().starts_with(k.as_str()))
        })
        .collect();
    let figures = recordings::evaluate_all(&d, &all, &settings);
    for f in &figures {
        println!("{}", f.line());
    }
    let pick = |g: fn(&recordings::Figures) -> Option<f64>| -> Vec<f64> {
        figures.iter().filter_map(g).collect()
    };
    let armse = pick(|f| f.armse_m);
    if !armse.is_empty() {
        println!(
            "pyshoe ARMSE: median {:.3} m, 90th pct {:.3} m, worst {:.3} m ({} trials)",
            recordings::quantile(&armse, 0.5),
            recordings::quantile(&armse, 0.9),
            recordings::quantile(&armse, 1.0),
            armse.len()
        );
    }
    let mut kinds: Vec<String> = figures
        .iter()
        .filter(|f| f.stride_ratio.is_some())
        .map(|f| f.kind.clone())
        .collect();
    kinds.sort();
    kinds.dedup();
    if !kinds.is_empty() {
        let by_kind: Vec<String> = kinds
            .iter()
            .map(|k| {
                let r: Vec<f64> = figures
                    .iter()
                    .filter(|f| &f.kind == k)
                    .filter_map(|f| f.stride_ratio)
                    .collect();
                format!("{k} {:.3}", recordings::quantile(&r, 0.5))
            })
            .collect();
        println!(
            "pyshoe stride length, ours / Vicon, median over trials: {}",
            by_kind.join(", ")
        );
    }
    let nis = pick(|f| Some(f.zupt_mean_nis));
    let cov = pick(|f| f.coverage_95);
    println!(
        "mean ZUPT NIS: median {:.2}, range {:.2}..{:.2}; coverage: median {:.0} %, range {:.0}..{:.0} %",
        recordings::quantile(&nis, 0.5),
        recordings::quantile(&nis, 0.0),
        recordings::quantile(&nis, 1.0),
        100.0 * recordings::quantile(&cov, 0.5),
        100.0 * recordings::quantile(&cov, 0.0),
        100.0 * recordings::quantile(&cov, 1.0)
    );
}
