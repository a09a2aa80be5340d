//! The ranges of the settings' schema ([`super::schema`]) enforced: every number within its bounds, named when
//! it is not. `TrackerSettings::validate` runs it after the checks of each group.
/// Every number of `settings` within its range in [`super::schema`], naming the setting that is not (a setting of 1e300 s is
/// refused, not run). NaN has no JSON form and is `validate`'s to refuse.
pub fn check_ranges(settings: &crate::estimator::TrackerSettings) -> crate::Result<()> {
    let mut numbers = Numbers::default();
    serde::Serialize::serialize(settings, &mut numbers).expect("settings serialise");
    for s in super::schema::TRACKER_SETTINGS {
        let Some(&(_, v)) = numbers.found.iter().find(|(p, _)| *p == s.path) else {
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

/// The settings' numbers by dotted path (`ekf.max_dt_s`), read through their `Serialize`: a serializer that
/// keeps numbers and skips the rest. (`serde_json::to_value` did the same for 24 kB of the page's wasm.)
#[derive(Default)]
struct Numbers {
    group: &'static str,
    found: Vec<(String, f64)>,
    key: &'static str,
}

/// Nothing to report: the settings always serialise.
#[derive(Debug)]
struct Never;

impl std::fmt::Display for Never {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("settings do not serialise")
    }
}

impl std::error::Error for Never {}

impl serde::ser::Error for Never {
    fn custom<T: std::fmt::Display>(_: T) -> Self {
        Never
    }
}

use serde::ser::{Impossible, Serialize, SerializeStruct, Serializer};

impl Numbers {
    fn number(&mut self, v: f64) -> Result<(), Never> {
        if !self.group.is_empty() {
            self.found.push((format!("{}.{}", self.group, self.key), v));
        }
        Ok(())
    }
}

impl Serializer for &mut Numbers {
    type Ok = ();
    type Error = Never;
    type SerializeSeq = Impossible<(), Never>;
    type SerializeTuple = Impossible<(), Never>;
    type SerializeTupleStruct = Impossible<(), Never>;
    type SerializeTupleVariant = Impossible<(), Never>;
    type SerializeMap = Impossible<(), Never>;
    type SerializeStruct = Self;
    type SerializeStructVariant = Impossible<(), Never>;

    fn serialize_f64(self, v: f64) -> Result<(), Never> {
        self.number(v)
    }
    fn serialize_f32(self, v: f32) -> Result<(), Never> {
        self.number(v.into())
    }
    fn serialize_u64(self, v: u64) -> Result<(), Never> {
        self.number(v as f64)
    }
    fn serialize_u32(self, v: u32) -> Result<(), Never> {
        self.number(v.into())
    }
    fn serialize_u16(self, v: u16) -> Result<(), Never> {
        self.number(v.into())
    }
    fn serialize_u8(self, v: u8) -> Result<(), Never> {
        self.number(v.into())
    }
    fn serialize_i64(self, v: i64) -> Result<(), Never> {
        self.number(v as f64)
    }
    fn serialize_i32(self, v: i32) -> Result<(), Never> {
        self.number(v.into())
    }
    fn serialize_i16(self, v: i16) -> Result<(), Never> {
        self.number(v.into())
    }
    fn serialize_i8(self, v: i8) -> Result<(), Never> {
        self.number(v.into())
    }
    fn serialize_some<T: ?Sized + Serialize>(self, v: &T) -> Result<(), Never> {
        v.serialize(self)
    }
    fn serialize_bool(self, _: bool) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_char(self, _: char) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_str(self, _: &str) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_none(self) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_unit(self) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), Never> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<(), Never> {
        Ok(())
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, Never> {
        Err(Never)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, Never> {
        Err(Never)
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, Never> {
        Err(Never)
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, Never> {
        Err(Never)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, Never> {
        Err(Never)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, Never> {
        Ok(self)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, Never> {
        Err(Never)
    }
}

impl SerializeStruct for &mut Numbers {
    type Ok = ();
    type Error = Never;

    /// The top level's fields are the groups (`stance`, `ekf`); theirs are the settings.
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), Never> {
        if self.group.is_empty() {
            self.group = key;
            value.serialize(&mut **self)?;
            self.group = "";
        } else {
            self.key = key;
            value.serialize(&mut **self)?;
        }
        Ok(())
    }
    fn end(self) -> Result<(), Never> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_number_of_the_settings_is_found_by_its_path() {
        let mut settings = crate::estimator::TrackerSettings::default();
        settings.ekf.hde_base_deg = Some(10.0);
        let mut numbers = Numbers::default();
        serde::Serialize::serialize(&settings, &mut numbers).unwrap();
        let json = serde_json::to_value(&settings).unwrap();
        for s in super::super::schema::TRACKER_SETTINGS {
            let (group, key) = s.path.split_once('.').unwrap();
            let want = json[group][key].as_f64();
            let got = numbers
                .found
                .iter()
                .find(|(p, _)| p == s.path)
                .map(|(_, v)| *v);
            assert_eq!(got, want, "{}", s.path);
        }
    }
}
