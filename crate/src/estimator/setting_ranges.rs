//! The ranges of the settings' schema ([`super::schema`]) enforced: every number within its bounds, named when
//! it is not. `TrackerSettings::validate` runs it after the checks of each group.
/// Every number of `settings` within its range in [`super::schema`], naming the setting that is not (a setting of 1e300 s is
/// refused, not run). NaN has no JSON form and is `validate`'s to refuse.
pub fn check_ranges(settings: &crate::estimator::TrackerSettings) -> crate::Result<()> {
    let json = serde_json::to_value(settings).expect("settings serialise");
    for s in super::schema::TRACKER_SETTINGS {
        let (group, key) = s.path.split_once('.').expect("group.key");
        let Some(v) = json[group][key].as_f64() else {
            continue;
        };
        let unit = if s.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", s.unit)
        };
        if let Some(min) = s.min {
            if v < min || (s.min_exclusive && v == min) {
                let how = if s.min_exclusive { "above" } else { "at least" };
                return Err(crate::error::setting(
                    s.path,
                    format!("must be {how} {min}{unit}, got {}", number(v)),
                ));
            }
        }
        if let Some(max) = s.max {
            if v > max || (s.max_exclusive && v == max) {
                let how = if s.max_exclusive { "below" } else { "at most" };
                return Err(crate::error::setting(
                    s.path,
                    format!("must be {how} {max}{unit}, got {}", number(v)),
                ));
            }
        }
    }
    Ok(())
}

/// A number as a person writes it: 1e300, not three hundred digits.
fn number(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}
