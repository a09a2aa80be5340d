//! The settings' schema: for every tracker setting its path, label, unit, range and help, in one place. The
//! page's settings panel is generated from it (wasm `settingsSchema`), and a test holds it to the settings'
//! JSON and to their checks (`validate`), so a new setting cannot go undescribed.
use serde::Serialize;

/// One setting as a person sees it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SettingInfo {
    /// Dotted path in the settings JSON, e.g. `ekf.zupt_velocity_var_m2ps2`.
    pub path: &'static str,
    /// Short label.
    pub label: &'static str,
    /// Unit as shown ("" for none, `fraction`, `samples`, ...); the help says whether a number is a sigma or
    /// a variance.
    pub unit: &'static str,
    /// Lowest accepted value, if any.
    pub min: Option<f64>,
    /// Whether `min` itself is refused.
    pub min_exclusive: bool,
    /// Highest accepted value, if any.
    pub max: Option<f64>,
    /// Whether `max` itself is refused.
    pub max_exclusive: bool,
    /// The accepted words, for a setting that is a choice.
    pub choices: &'static [&'static str],
    /// What it does, in a line.
    pub help: &'static str,
}

/// The groups of the settings JSON, with their titles.
pub const TRACKER_SETTING_GROUPS: &[(&str, &str)] = &[
    ("stance", "Stance detection (§2.3)"),
    ("ekf", "Filter: noise, updates and start (§2.2–2.4)"),
];

/// Every setting of [`crate::estimator::TrackerSettings`], in the order the page shows them. Cross-setting rules
/// (a lower bound below its upper bound) are `validate`'s alone.
pub const TRACKER_SETTINGS: &[SettingInfo] = &concat::<{ STANCE.len() + EKF.len() }>(STANCE, EKF);

mod ekf;
mod stance;
use ekf::EKF;
use stance::STANCE;

/// `a` then `b`, at compile time.
const fn concat<const N: usize>(a: &[SettingInfo], b: &[SettingInfo]) -> [SettingInfo; N] {
    let mut out = [a[0]; N];
    let mut i = 0;
    while i < a.len() {
        out[i] = a[i];
        i += 1;
    }
    while i < N {
        out[i] = b[i - a.len()];
        i += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimator::TrackerSettings;

    fn paths_of(v: &serde_json::Value, prefix: &str, out: &mut Vec<String>) {
        if let Some(m) = v.as_object() {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                if x.is_object() {
                    paths_of(x, &p, out);
                } else {
                    out.push(p);
                }
            }
        }
    }

    #[test]
    fn every_setting_is_described_once() {
        let mut json = Vec::new();
        paths_of(
            &serde_json::to_value(TrackerSettings::default()).unwrap(),
            "",
            &mut json,
        );
        let mut schema: Vec<String> = TRACKER_SETTINGS
            .iter()
            .map(|s| s.path.to_string())
            .collect();
        json.sort();
        schema.sort();
        assert_eq!(json, schema);
        assert!(TRACKER_SETTINGS
            .iter()
            .all(|s| !s.label.is_empty() && !s.help.is_empty()));
    }

    fn with(path: &str, v: f64) -> TrackerSettings {
        let mut json = serde_json::to_value(TrackerSettings::default()).unwrap();
        let (group, key) = path.split_once('.').unwrap();
        json[group][key] = if json[group][key].is_u64() {
            serde_json::json!(v as u64)
        } else {
            serde_json::json!(v)
        };
        serde_json::from_value(json).unwrap()
    }

    #[test]
    fn the_ranges_are_the_ones_validate_enforces() {
        assert!(TrackerSettings::default().validate().is_ok());
        for s in TRACKER_SETTINGS {
            let default = &serde_json::to_value(TrackerSettings::default()).unwrap()
                [s.path.split_once('.').unwrap().0][s.path.split_once('.').unwrap().1];
            if !default.is_number() {
                continue;
            }
            let integer = default.is_u64();
            for (bound, exclusive, outside) in [
                (s.min, s.min_exclusive, -1.0),
                (s.max, s.max_exclusive, 1.0),
            ] {
                let Some(b) = bound else { continue };
                let beyond = if exclusive { b } else { b + outside };
                if integer && beyond < 0.0 {
                    continue; // an unsigned setting cannot be given below 0
                }
                let e = with(s.path, beyond)
                    .validate()
                    .expect_err(s.path)
                    .to_string();
                assert!(e.contains(s.path), "{}: {e}", s.path);
            }
        }
    }
}
