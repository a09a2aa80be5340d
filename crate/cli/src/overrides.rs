//! `--set key=value`: one setting changed on the command line by its dotted path in the settings JSON
//! (`--set ekf.hde_enabled=true`, `--set stance.detector=shoe`). The value is JSON where it parses as JSON
//! (numbers, booleans, arrays), a string otherwise. A path that names no setting is an error that suggests the
//! nearest one; the result goes through the settings' own deserialisation and checks, as a file would.
use crate::inputs::flag_error;
use footpath::Error;
use serde_json::Value;

/// Apply each `key=value` of `assignments` to `settings` (the full settings as JSON), in order.
pub fn apply_all(settings: &mut Value, assignments: &[String]) -> Result<(), Error> {
    for a in assignments {
        apply(settings, a)?;
    }
    Ok(())
}

/// Apply one `key=value`.
fn apply(settings: &mut Value, assignment: &str) -> Result<(), Error> {
    let Some((path, text)) = assignment.split_once('=') else {
        return Err(flag_error(
            "--set",
            format!("`{assignment}`: expected key=value, e.g. --set ekf.hde_enabled=true"),
        ));
    };
    let path = path.trim();
    let value = serde_json::from_str::<Value>(text.trim())
        .unwrap_or_else(|_| Value::String(text.trim().to_string()));
    let mut node = settings;
    let keys: Vec<&str> = path.split('.').collect();
    for (depth, key) in keys.iter().enumerate() {
        let here = keys[..depth].join(".");
        let Some(object) = node.as_object_mut() else {
            return Err(flag_error(
                "--set",
                format!("`{path}`: `{here}` is a value, not a group of settings"),
            ));
        };
        if !object.contains_key(*key) {
            let known: Vec<&String> = object.keys().collect();
            let nearest = known
                .iter()
                .max_by_key(|k| common_prefix(k, key))
                .filter(|k| common_prefix(k, key) >= 2);
            let prefix = if here.is_empty() {
                String::new()
            } else {
                format!("{here}.")
            };
            let hint = match nearest {
                Some(k) => format!("; did you mean `{prefix}{k}`?"),
                None => format!(
                    "; the settings here are: {}",
                    known
                        .iter()
                        .map(|k| k.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            return Err(flag_error(
                "--set",
                format!("`{path}`: no setting `{prefix}{key}`{hint} (`footpath settings` lists them all)"),
            ));
        }
        node = object.get_mut(*key).expect("checked");
    }
    if node.is_object() {
        return Err(flag_error(
            "--set",
            format!("`{path}` is a group of settings: name one of them"),
        ));
    }
    *node = value;
    Ok(())
}

/// Length of the common prefix of two names, in characters.
fn common_prefix(a: &str, b: &str) -> usize {
    a.chars().zip(b.chars()).take_while(|(x, y)| x == y).count()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> Value {
        serde_json::json!({"ekf": {"hde_enabled": false, "zupt_velocity_var_m2ps2": 1e-4}, "stance": {"detector": "adaptive"}})
    }

    #[test]
    fn values_are_json_or_strings() {
        let mut s = settings();
        apply_all(
            &mut s,
            &[
                "ekf.hde_enabled=true".into(),
                "stance.detector=shoe".into(),
                "ekf.zupt_velocity_var_m2ps2=2e-4".into(),
            ],
        )
        .unwrap();
        assert_eq!(s["ekf"]["hde_enabled"], Value::Bool(true));
        assert_eq!(s["stance"]["detector"], Value::String("shoe".into()));
        assert_eq!(s["ekf"]["zupt_velocity_var_m2ps2"].as_f64(), Some(2e-4));
    }

    #[test]
    fn a_wrong_path_names_the_nearest_setting() {
        let e = apply(&mut settings(), "ekf.zupt_velocity_var=1")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("did you mean `ekf.zupt_velocity_var_m2ps2`?"),
            "{e}"
        );
        let e = apply(&mut settings(), "ekf=1").unwrap_err().to_string();
        assert!(e.contains("is a group of settings"), "{e}");
        let e = apply(&mut settings(), "ekf.hde_enabled")
            .unwrap_err()
            .to_string();
        assert!(e.contains("expected key=value"), "{e}");
        let e = apply(&mut settings(), "ekf.hde_enabled.x=1")
            .unwrap_err()
            .to_string();
        assert!(e.contains("is a value, not a group"), "{e}");
    }
}
